set(TAPELINE_TEST_OUTPUT_DIR ${CMAKE_BINARY_DIR}/test-output)
file(MAKE_DIRECTORY ${TAPELINE_TEST_OUTPUT_DIR})
# CGAL's data meshes (Debian libcgal-demo, installed by scripts/install-deps.sh): real CAD meshes this project did not
# make, for the feature-curve tests. The tests fail (naming the package) when they are missing.
set(TAPELINE_CGAL_DATA_TAR /usr/share/doc/libcgal-dev/data.tar.gz)
set(TAPELINE_CGAL_MESHES ${CMAKE_BINARY_DIR}/cgal-data/data/meshes)
if(EXISTS ${TAPELINE_CGAL_DATA_TAR} AND NOT EXISTS ${TAPELINE_CGAL_MESHES}/fandisk.off)
  file(ARCHIVE_EXTRACT INPUT ${TAPELINE_CGAL_DATA_TAR} DESTINATION ${CMAKE_BINARY_DIR}/cgal-data PATTERNS "data/meshes/*.off")
endif()
configure_file(support/test_paths.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/test_paths.hpp @ONLY)

# One test executable per library; the files mirror the public headers.
add_executable(geometry_tests
  geometry/imaging_plane_test.cpp
  geometry/mesh_io_test.cpp
  geometry/panel_generator_test.cpp
  geometry/scissor_test.cpp
  geometry/scissor_coarse_test.cpp
  geometry/stroke_test.cpp
  geometry/primitive_fit_test.cpp
  geometry/beautify_test.cpp
  geometry/feature_curves_test.cpp
  geometry/feature_curves_cgal_test.cpp
  geometry/planar_curve_test.cpp
  geometry/offset_candidates_test.cpp
  geometry/tangent_connection_test.cpp
  geometry/close_loop_test.cpp
  geometry/project_loop_test.cpp
  geometry/sketch_test.cpp)
target_include_directories(geometry_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(geometry_tests PRIVATE tapeline::geometry nlohmann_json::nlohmann_json GTest::gtest_main tapeline::warnings)
if(TAPELINE_SANITIZE)
  # Tests whose size only serves a figure (the same code runs at a smaller size) skip under the sanitizers.
  target_compile_definitions(geometry_tests PRIVATE TAPELINE_SANITIZED=1)
endif()
gtest_discover_tests(geometry_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

add_executable(input_tests
  input/hid_descriptor_test.cpp
  input/pen_stream_test.cpp
  input/device_test.cpp)
target_include_directories(input_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(input_tests PRIVATE tapeline::input nlohmann_json::nlohmann_json glfw GTest::gtest_main tapeline::warnings)
gtest_discover_tests(input_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_executable(render_tests
  engine/golden.cpp
  engine/render_test.cpp)
target_include_directories(render_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(render_tests PRIVATE tapeline::engine tapeline::geometry nlohmann_json::nlohmann_json
  GTest::gtest_main tapeline::warnings)
# Mesa's lavapipe keeps allocations alive until process exit; LeakSanitizer would report them as ours.
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

# The command line, as a user meets it.
set(cli $<TARGET_FILE:tapeline>)
add_test(NAME cli.help COMMAND ${cli} --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "render.*info.*generate-panel")
add_test(NAME cli.render_missing_mesh COMMAND ${cli} render --mesh ${CMAKE_BINARY_DIR}/nope.ply --out ${TAPELINE_TEST_OUTPUT_DIR}/x.png)
set_tests_properties(cli.render_missing_mesh PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.render_missing_mesh_message COMMAND ${cli} render --mesh ${CMAKE_BINARY_DIR}/nope.ply --out ${TAPELINE_TEST_OUTPUT_DIR}/x.png)
set_tests_properties(cli.render_missing_mesh_message PROPERTIES PASS_REGULAR_EXPRESSION "nope.ply: no such file")
add_test(NAME cli.render_no_device COMMAND ${cli} render --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --device no-such-gpu --out ${TAPELINE_TEST_OUTPUT_DIR}/x.png)
set_tests_properties(cli.render_no_device PROPERTIES PASS_REGULAR_EXPRESSION "no device with a graphics queue matching 'no-such-gpu'")
add_test(NAME cli.render_default_panel COMMAND ${cli} render --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply
  --curves ${CMAKE_SOURCE_DIR}/assets/panel/ground_truth.json --view orbit:-30,20 --size 400x300 --wireframe --validation
  --out ${TAPELINE_TEST_OUTPUT_DIR}/cli_render.png)
set_tests_properties(cli.render_default_panel PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*cli_render.png" ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
add_test(NAME cli.info_bunny COMMAND ${cli} info --mesh /usr/share/glmark2/models/bunny.obj)
set_tests_properties(cli.info_bunny PROPERTIES PASS_REGULAR_EXPRESSION "boundary loops")
add_test(NAME cli.generate_panel COMMAND ${cli} generate-panel --faces 5000 --triangulation scan --scan-noise 0.05 --out ${TAPELINE_TEST_OUTPUT_DIR}/gen)
set_tests_properties(cli.generate_panel PROPERTIES PASS_REGULAR_EXPRESSION "ground_truth.json")
add_test(NAME cli.bad_view COMMAND ${cli} render --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --view sideways --out ${TAPELINE_TEST_OUTPUT_DIR}/x.png)
set_tests_properties(cli.bad_view PROPERTIES PASS_REGULAR_EXPRESSION "expected 'driver' or 'orbit:AZ,EL'")
add_test(NAME cli.cut_glovebox COMMAND ${cli} cut --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply
  --loop ${CMAKE_SOURCE_DIR}/assets/loops/glovebox.json --move-out 40 --out ${TAPELINE_TEST_OUTPUT_DIR}/cut)
set_tests_properties(cli.cut_glovebox PROPERTIES PASS_REGULAR_EXPRESSION "subpanel_moved.*report.json")
add_test(NAME cli.cut_report_fields COMMAND ${CMAKE_COMMAND} -DREPORT=${TAPELINE_TEST_OUTPUT_DIR}/cut/report.json
  -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_cut_report.cmake)
set_tests_properties(cli.cut_report_fields PROPERTIES DEPENDS cli.cut_glovebox)
add_test(NAME cli.cut_bad_loop COMMAND ${cli} cut --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply
  --loop ${CMAKE_SOURCE_DIR}/tests/support/loop_off_panel.json --out ${TAPELINE_TEST_OUTPUT_DIR}/cut_bad)
set_tests_properties(cli.cut_bad_loop PROPERTIES PASS_REGULAR_EXPRESSION "loop_off_panel.json: loop point 0 .* is off the panel")

add_test(NAME cli.beautify COMMAND ${cli} beautify --strokes ${CMAKE_CURRENT_SOURCE_DIR}/support/strokes_circle_and_dot.json
  --out ${TAPELINE_TEST_OUTPUT_DIR}/candidates.json)
set_tests_properties(cli.beautify PROPERTIES PASS_REGULAR_EXPRESSION "stroke 0: circle R 25.0 mm.*wrote .*candidates.json \\(2 strokes, 1 refused")
add_test(NAME cli.beautify_fields COMMAND ${CMAKE_COMMAND} -DCANDIDATES=${TAPELINE_TEST_OUTPUT_DIR}/candidates.json
  -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_candidates.cmake)
set_tests_properties(cli.beautify_fields PROPERTIES DEPENDS cli.beautify)
add_test(NAME cli.beautify_missing COMMAND ${cli} beautify --strokes ${CMAKE_BINARY_DIR}/nope.json --out ${TAPELINE_TEST_OUTPUT_DIR}/c.json)
set_tests_properties(cli.beautify_missing PROPERTIES PASS_REGULAR_EXPRESSION "nope.json: cannot open stroke file")

add_test(NAME cli.features COMMAND ${cli} features --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply
  --out ${TAPELINE_TEST_OUTPUT_DIR}/features.json)
set_tests_properties(cli.features PROPERTIES PASS_REGULAR_EXPRESSION "extracted [0-9]+ curves \\(1 sharp, [0-9]+ fillet boundaries, 1 outline\\).*exact path.*wrote .*features.json")
add_test(NAME cli.features_import COMMAND ${cli} features --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply
  --import ${TAPELINE_TEST_OUTPUT_DIR}/features.json --out ${TAPELINE_TEST_OUTPUT_DIR}/features_again.json)
set_tests_properties(cli.features_import PROPERTIES PASS_REGULAR_EXPRESSION "imported [0-9]+ curves" DEPENDS cli.features)
# Raw fandisk (1.45 units across) read as mm: the warning names the size and the likely unit.
add_test(NAME cli.features_units_warning COMMAND ${cli} features --mesh ${TAPELINE_CGAL_MESHES}/fandisk.off)
set_tests_properties(cli.features_units_warning PROPERTIES
  PASS_REGULAR_EXPRESSION "fandisk.off: warning: the mesh is 1.45[0-9]* mm across .*implausible for an instrument-panel part: if the file is in m, read it with --units m")
add_test(NAME cli.features_units_m COMMAND ${cli} features --mesh ${TAPELINE_CGAL_MESHES}/fandisk.off --units m)
set_tests_properties(cli.features_units_m PROPERTIES PASS_REGULAR_EXPRESSION "extracted [0-9]+ curves \\([1-9][0-9]* sharp"
  FAIL_REGULAR_EXPRESSION "warning")
# A mesh whose faces disagree on orientation (CGAL's cube-shuffled: a cube's faces, some flipped, some not joined):
# every command that reads a mesh says so and offers --repair; with it, the cube's 12 creases, as on cube.off.
add_test(NAME cli.features_broken_mesh_warns COMMAND ${cli} features --mesh ${TAPELINE_CGAL_MESHES}/cube-shuffled.off --units m)
set_tests_properties(cli.features_broken_mesh_warns PROPERTIES PASS_REGULAR_EXPRESSION
  "cube-shuffled.off: warning: 5 faces could not join their neighbours.*cube-shuffled.off: warning: 9 edges with inconsistent orientation.*--repair welds")
add_test(NAME cli.features_repair COMMAND ${cli} features --mesh ${TAPELINE_CGAL_MESHES}/cube-shuffled.off --units m --repair)
set_tests_properties(cli.features_repair PROPERTIES PASS_REGULAR_EXPRESSION
  "repaired: flipped [0-9]+ faces.*extracted 12 curves \\(12 sharp, 0 fillet boundaries, 0 outline\\)")
add_test(NAME cli.info_repair_out COMMAND ${cli} info --mesh ${TAPELINE_CGAL_MESHES}/cube-shuffled.off --units m --repair
  --out ${TAPELINE_TEST_OUTPUT_DIR}/cube_repaired.ply)
set_tests_properties(cli.info_repair_out PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*cube_repaired.ply \\(12 faces, in mm\\)")
# The repaired copy reads without a warning and gives the same curves.
add_test(NAME cli.features_repaired_copy COMMAND ${cli} features --mesh ${TAPELINE_TEST_OUTPUT_DIR}/cube_repaired.ply)
set_tests_properties(cli.features_repaired_copy PROPERTIES DEPENDS cli.info_repair_out
  PASS_REGULAR_EXPRESSION "extracted 12 curves \\(12 sharp, 0 fillet boundaries, 0 outline\\)" FAIL_REGULAR_EXPRESSION "warning")
add_test(NAME cli.features_bad_units COMMAND ${cli} features --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --units furlong)
set_tests_properties(cli.features_bad_units PROPERTIES PASS_REGULAR_EXPRESSION "furlong")
add_test(NAME cli.features_missing COMMAND ${cli} features --mesh ${CMAKE_BINARY_DIR}/nope.ply)
set_tests_properties(cli.features_missing PROPERTIES PASS_REGULAR_EXPRESSION "nope.ply: no such file")

# `tapeline bench`: the benchmarks of bench/ (their figures are reported in issue notes, never asserted).
if(TAPELINE_BENCH)
  add_test(NAME cli.bench_list COMMAND ${cli} bench --list)
  set_tests_properties(cli.bench_list PROPERTIES
    PASS_REGULAR_EXPRESSION "BM_Scissor/60000.*BM_ExtractFeatures/4000000.*BM_ExtractFeaturesScan/1000000.*BM_Beautify2000")
  add_test(NAME cli.bench_pen_reports COMMAND ${cli} bench --filter DecodePenReports --json ${TAPELINE_TEST_OUTPUT_DIR}/bench.json)
  set_tests_properties(cli.bench_pen_reports PROPERTIES PASS_REGULAR_EXPRESSION "BM_DecodePenReports +[0-9]+ ns")
else()
  add_test(NAME cli.bench_unavailable COMMAND ${cli} bench)
  set_tests_properties(cli.bench_unavailable PROPERTIES PASS_REGULAR_EXPRESSION "this build has no benchmarks")
endif()

# The app window: a real Vulkan swapchain under Xvfb (depth 24: depth 16 offers no surface formats).
add_test(NAME view.xvfb_swapchain COMMAND xvfb-run -a -s "-screen 0 1280x1024x24" ${cli} view
  --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --curves ${CMAKE_SOURCE_DIR}/assets/panel/ground_truth.json
  --frames 10 --validation --screenshot ${TAPELINE_TEST_OUTPUT_DIR}/view.png)
set_tests_properties(view.xvfb_swapchain PROPERTIES RUN_SERIAL TRUE TIMEOUT 300
  PASS_REGULAR_EXPRESSION "input: no pen tablet found; using the mouse.*presented 10 frames on llvmpipe.*validation messages: 0" ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
add_test(NAME view.no_display COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY ${cli} view
  --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply)
set_tests_properties(view.no_display PROPERTIES PASS_REGULAR_EXPRESSION "no display: cannot open a window")

# Pen input from real captures (../shared/data/hid).
set(hid_data ${CMAKE_SOURCE_DIR}/../shared/data/hid)
add_test(NAME cli.pen_describe COMMAND ${cli} pen describe ${hid_data}/descriptors/wacom/wacom-cintiq-pro-16__0003-056a-0350-000b__whd.rdesc.bin)
set_tests_properties(cli.pen_describe PROPERTIES PASS_REGULAR_EXPRESSION "\"report_id\": 16")
add_test(NAME cli.pen_replay COMMAND ${cli} pen replay --json ${hid_data}/recordings/xp-pen-artist-16-pro__0003-28bd-900a__pen-pressure.hid)
set_tests_properties(cli.pen_replay PROPERTIES PASS_REGULAR_EXPRESSION "\"tip\":true")
add_test(NAME cli.pen_replay_vendor_mode COMMAND ${cli} pen replay ${hid_data}/recordings/huion-kamvas-gt-191__0003-256c-006e__pen-pressure.hid)
set_tests_properties(cli.pen_replay_vendor_mode PROPERTIES PASS_REGULAR_EXPRESSION "huion-kamvas-gt-191.*describes no pen report")
add_test(NAME cli.pen_replay_proximity COMMAND ${cli} pen replay --json ${hid_data}/recordings/yiynova-mvp20u-rh__0003-5543-004d__pen-pressure.hid)
set_tests_properties(cli.pen_replay_proximity PROPERTIES PASS_REGULAR_EXPRESSION "\"event\":\"device_added\".*\"event\":\"proximity_in\".*\"tip\":true.*\"event\":\"proximity_out\".*\"event\":\"device_removed\"")
add_test(NAME cli.pen_list COMMAND ${cli} pen list)
set_tests_properties(cli.pen_list PROPERTIES PASS_REGULAR_EXPRESSION "pen tablet\\(s\\)")
add_test(NAME cli.pen_record_no_device COMMAND ${cli} pen record --out ${TAPELINE_TEST_OUTPUT_DIR}/rec.hid --seconds 1)
set_tests_properties(cli.pen_record_no_device PROPERTIES PASS_REGULAR_EXPRESSION "no pen tablet to record from")

# The sketch on the bundled panel (tests/data/sketch, made by make_strokes.py): Fig. 9 and 10 drawn, closed,
# projected and cut; every kind of bad input refused with a message naming the file or flag and the reason.
set(sketch_data ${CMAKE_CURRENT_SOURCE_DIR}/data/sketch)
set(panel_args --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --curves ${CMAKE_SOURCE_DIR}/assets/panel/ground_truth.json)
foreach(scene centre_stack_offset_loop hood_loop)
  add_test(NAME cli.sketch_${scene} COMMAND ${cli} sketch ${panel_args} --strokes ${sketch_data}/${scene}.json
    --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_${scene})
  set_tests_properties(cli.sketch_${scene} PROPERTIES FIXTURES_SETUP sketch_${scene}
    PASS_REGULAR_EXPRESSION "loop of 4 curves.*0 misses\\); wrote .*loop,loop3d,report")
  add_test(NAME cli.cut_sketched_${scene} COMMAND ${cli} cut --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply
    --loop ${TAPELINE_TEST_OUTPUT_DIR}/sketch_${scene}/loop.json --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_${scene}/cut)
  set_tests_properties(cli.cut_sketched_${scene} PROPERTIES FIXTURES_REQUIRED sketch_${scene}
    PASS_REGULAR_EXPRESSION "cut [0-9]+ faces")
endforeach()
# A CAD part this project did not make, in metres: CGAL's fandisk, its curves extracted by the command itself.
add_test(NAME cli.sketch_fandisk_in_metres COMMAND ${cli} sketch --mesh ${TAPELINE_CGAL_MESHES}/fandisk.off --units m
  --strokes ${sketch_data}/fandisk_step_loop.json --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_fandisk)
set_tests_properties(cli.sketch_fandisk_in_metres PROPERTIES PASS_REGULAR_EXPRESSION
  "stroke 0: offset 40.0 mm[^\n]*\nstroke 1: offset 40.0 mm[^\n]*\nstroke 2: offset 40.0 mm[^\n]*\nloop of 3 curves.*0 misses")
add_test(NAME cli.sketch_typed_offset COMMAND ${cli} sketch ${panel_args} --strokes ${sketch_data}/hood_loop.json
  --offset 0:12 --offset 1:-10 --choose 2:0 --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_typed)
set_tests_properties(cli.sketch_typed_offset PROPERTIES
  PASS_REGULAR_EXPRESSION "stroke 0: offset 12.0 mm right of feature 3.*stroke 1: offset 10.0 mm right of feature 0")
add_test(NAME cli.beautify_against_curves COMMAND ${cli} beautify --strokes ${sketch_data}/degenerate.json ${panel_args}
  --out ${TAPELINE_TEST_OUTPUT_DIR}/constrained_candidates.json)
set_tests_properties(cli.beautify_against_curves PROPERTIES
  PASS_REGULAR_EXPRESSION "stroke 0: offset 12.0 mm right of feature 3.*wrote .* \\(3 strokes, 2 refused")
# Bad input.
set(sketch_errors
  "bad_plane|hood_loop.json|plane.right is not unit length"
  "degenerate|hood_loop.json|degenerate.json: stroke 1: stroke has 0 sample"
  "open_loop|hood_loop.json|do not close into a loop: stroke 0 .line. dangles"
  "hood_loop|far_curves.json|far_curves.json: 6 of 6 curve points lie farther than 1 mm from .*not of this mesh")
foreach(case ${sketch_errors})
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 strokes)
  list(GET parts 1 curves)
  list(GET parts 2 message)
  set(curves_file ${CMAKE_SOURCE_DIR}/assets/panel/ground_truth.json)
  if(curves STREQUAL "far_curves.json")
    set(curves_file ${sketch_data}/far_curves.json)
  endif()
  set(name cli.sketch_refuses_${strokes}_${curves})
  add_test(NAME ${name} COMMAND ${cli} sketch --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --curves ${curves_file}
    --strokes ${sketch_data}/${strokes}.json --out ${TAPELINE_TEST_OUTPUT_DIR}/${name})
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${message}")
  add_test(NAME ${name}_exit COMMAND ${cli} sketch --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --curves ${curves_file}
    --strokes ${sketch_data}/${strokes}.json --out ${TAPELINE_TEST_OUTPUT_DIR}/${name}_exit)
  set_tests_properties(${name}_exit PROPERTIES WILL_FAIL TRUE)
endforeach()
# A loop that does not close writes no loop.json.
add_test(NAME cli.sketch_open_loop_writes_no_loop COMMAND ${CMAKE_COMMAND} -E cat
  ${TAPELINE_TEST_OUTPUT_DIR}/cli.sketch_refuses_open_loop_hood_loop.json/loop.json)
set_tests_properties(cli.sketch_open_loop_writes_no_loop PROPERTIES WILL_FAIL TRUE
  DEPENDS cli.sketch_refuses_open_loop_hood_loop.json)
add_test(NAME cli.sketch_choose_out_of_range COMMAND ${cli} sketch ${panel_args} --strokes ${sketch_data}/hood_loop.json
  --choose 1:99 --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_choose)
set_tests_properties(cli.sketch_choose_out_of_range PROPERTIES
  PASS_REGULAR_EXPRESSION "--choose 1:99: stroke 1 has [0-9]+ candidates \\(0 to [0-9]+\\)")
add_test(NAME cli.sketch_choose_no_such_stroke COMMAND ${cli} sketch ${panel_args} --strokes ${sketch_data}/hood_loop.json
  --choose 9:0 --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_choose)
set_tests_properties(cli.sketch_choose_no_such_stroke PROPERTIES PASS_REGULAR_EXPRESSION "--choose 9:...: .*hood_loop.json has 4 strokes")
add_test(NAME cli.sketch_offset_of_a_connection COMMAND ${cli} sketch ${panel_args} --strokes ${sketch_data}/hood_loop.json
  --offset 2:5 --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_offset)
set_tests_properties(cli.sketch_offset_of_a_connection PROPERTIES PASS_REGULAR_EXPRESSION "--offset 2: stroke 2: a connection has no offset distance")
# Without --curves the sketch extracts the panel's feature curves itself. (The side, left or right, is the extracted
# curve's: its direction is the chain's, which the extraction does not fix.)
add_test(NAME cli.sketch_extracts_curves COMMAND ${cli} sketch --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply
  --strokes ${sketch_data}/hood_loop.json --out ${TAPELINE_TEST_OUTPUT_DIR}/sketch_extracted)
set_tests_properties(cli.sketch_extracts_curves PROPERTIES
  PASS_REGULAR_EXPRESSION "stroke 0: offset 12.1 mm (left|right) of feature [0-9]+.*stroke 2: connection.*loop of 4 curves")

# The review app, headless through the replay front-end (lavapipe, validation on).
add_executable(app_tests
  app/app_test.cpp
  app/recovery_test.cpp
  app/background_change_test.cpp
  app/session_io_test.cpp
  engine/golden.cpp)
target_include_directories(app_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/engine)
target_link_libraries(app_tests PRIVATE tapeline::review GTest::gtest_main tapeline::warnings)
gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

# The review app from the command line: a flow in a real window under Xvfb, the headless replay with its shots and
# session, and every refusal (one clear error, nothing written).
set(app_args --mesh ${CMAKE_SOURCE_DIR}/assets/panel/panel.ply --curves ${CMAKE_SOURCE_DIR}/assets/panel/ground_truth.json)
set(app_data ${CMAKE_CURRENT_SOURCE_DIR}/data/app)
add_test(NAME app.xvfb_window_fig11 COMMAND xvfb-run -a -s "-screen 0 1600x1000x24" ${cli} app ${app_args}
  --events ${app_data}/fig11_vent.jsonl --validation --screenshot ${TAPELINE_TEST_OUTPUT_DIR}/app_window.png)
set_tests_properties(app.xvfb_window_fig11 PROPERTIES RUN_SERIAL TRUE TIMEOUT 300
  PASS_REGULAR_EXPRESSION "presented [0-9]+ frames \\([0-9]+ while a cut was made\\) on llvmpipe.*1 strokes, 1 cuts, validation messages: 0"
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
add_test(NAME app.replay_fig9 COMMAND ${cli} replay ${app_args} --events ${app_data}/fig9_hood.jsonl --validation
  --shots ${TAPELINE_TEST_OUTPUT_DIR}/replay_shots --session-out ${TAPELINE_TEST_OUTPUT_DIR}/replay_fig9.json)
set_tests_properties(app.replay_fig9 PROPERTIES FIXTURES_SETUP replay_fig9 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0"
  PASS_REGULAR_EXPRESSION "4 strokes, 1 cuts, 6 shots, 0 commands refused; cut 0: [0-9]+ faces.*wrote .*replay_fig9.json")
# The saved session reopens (hash checked, geometry re-derived) and replays on.
add_test(NAME app.replay_from_session COMMAND ${cli} replay --session ${TAPELINE_TEST_OUTPUT_DIR}/replay_fig9.json
  --events ${app_data}/empty.jsonl)
set_tests_properties(app.replay_from_session PROPERTIES FIXTURES_REQUIRED replay_fig9
  PASS_REGULAR_EXPRESSION "4 strokes, 1 cuts" ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
add_test(NAME app.list_commands COMMAND ${cli} replay --list-commands)
set_tests_properties(app.list_commands PROPERTIES PASS_REGULAR_EXPRESSION "next_candidate.*set_offset MM.*undo.*save PATH.*driver_view")
set(app_errors
  "unknown_command|unknown command .explode. .tapeline replay --list-commands lists them."
  "truncated_session|truncated_session.json: not valid JSON"
  "wrong_version|wrong_version.json: session version 9 is not supported"
  "wrong_hash|wrong_hash.json: the session's panel .*panel.ply has changed since it was saved")
foreach(case ${app_errors})
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 message)
  if(name STREQUAL "unknown_command")
    set(run ${cli} replay ${app_args} --events ${app_data}/errors/unknown_command.jsonl
      --session-out ${TAPELINE_TEST_OUTPUT_DIR}/app_refused_${name}.json)
  else()
    set(run ${cli} replay --session ${app_data}/errors/${name}.json --events ${app_data}/empty.jsonl
      --session-out ${TAPELINE_TEST_OUTPUT_DIR}/app_refused_${name}.json)
  endif()
  add_test(NAME app.refuses_${name} COMMAND ${run})
  set_tests_properties(app.refuses_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${message}")
  add_test(NAME app.refuses_${name}_writes_nothing COMMAND ${CMAKE_COMMAND} -E cat
    ${TAPELINE_TEST_OUTPUT_DIR}/app_refused_${name}.json)
  set_tests_properties(app.refuses_${name}_writes_nothing PROPERTIES WILL_FAIL TRUE DEPENDS app.refuses_${name})
endforeach()
# SIGKILL mid-session, then recover the autosave: never corrupt, at most the last seconds lost.
add_test(NAME app.sigkill_and_recover COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/kill_and_recover.sh ${cli}
  ${CMAKE_SOURCE_DIR} ${TAPELINE_TEST_OUTPUT_DIR}/sigkill)
set_tests_properties(app.sigkill_and_recover PROPERTIES TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0"
  PASS_REGULAR_EXPRESSION "recovered the autosave .*: [1-4] strokes")
add_test(NAME app.export_session COMMAND ${cli} export --session ${TAPELINE_TEST_OUTPUT_DIR}/replay_fig9.json
  --format stl --out ${TAPELINE_TEST_OUTPUT_DIR}/export_fig9)
set_tests_properties(app.export_session PROPERTIES FIXTURES_REQUIRED replay_fig9 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0"
  PASS_REGULAR_EXPRESSION "panel.stl.*subpanel_0.stl.*loops.obj.*loops.json.*view.png")
# A real tablet's recording (../shared/data/hid) as the pen: decoded as a live device, mapped onto the window.
add_test(NAME app.replay_pen_recording COMMAND ${cli} replay ${app_args} --validation
  --pen-recording ${CMAKE_SOURCE_DIR}/../shared/data/hid/recordings/xp-pen-artist-16-pro__0003-28bd-900a__pen-coords.hid)
set_tests_properties(app.replay_pen_recording PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0"
  PASS_REGULAR_EXPRESSION "replayed 940 events: 3 strokes, 0 cuts")
