# libFuzzer targets (clang only). Built by scripts/test.sh into build-fuzz/ and run for a bounded time.
add_executable(fuzz_mesh_load fuzz_mesh_load.cpp)
target_link_libraries(fuzz_mesh_load PRIVATE tapeline::geometry)
target_link_options(fuzz_mesh_load PRIVATE -fsanitize=fuzzer)
add_executable(fuzz_hid fuzz_hid.cpp)
target_link_libraries(fuzz_hid PRIVATE tapeline::input)
target_link_options(fuzz_hid PRIVATE -fsanitize=fuzzer)
add_custom_target(fuzz_targets DEPENDS fuzz_mesh_load fuzz_hid)
