# Benchmarks (Google Benchmark). An object library (its static registrations must not be dropped by the
# linker) linked into `tapeline_bench` and into the app's `tapeline bench`. `cmake --build build --target
# bench` builds and runs them, printing a table.
add_library(tapeline_benchmarks OBJECT benchmarks.cpp sketch_benchmarks.cpp app_benchmarks.cpp)
target_compile_definitions(tapeline_benchmarks PRIVATE TAPELINE_BENCH_DATA_DIR="${CMAKE_BINARY_DIR}/bench-data"
  TAPELINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(tapeline_benchmarks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(tapeline_benchmarks PUBLIC tapeline::review tapeline::geometry tapeline::engine tapeline::input benchmark::benchmark
  PRIVATE tapeline::warnings)
add_executable(tapeline_bench bench_main.cpp)
target_link_libraries(tapeline_bench PRIVATE tapeline_benchmarks tapeline::warnings)
# The app's `tapeline bench` subcommand (app/ is the one target that links everything).
target_link_libraries(tapeline PRIVATE tapeline_benchmarks)
target_compile_definitions(tapeline PRIVATE TAPELINE_HAS_BENCH=1)
add_custom_target(bench
  COMMAND tapeline_bench --benchmark_counters_tabular=true
  COMMAND ${CMAKE_COMMAND} -E env bash ${CMAKE_SOURCE_DIR}/bench/peak_memory.sh $<TARGET_FILE:tapeline> ${CMAKE_BINARY_DIR}/bench-data
  DEPENDS tapeline_bench tapeline
  USES_TERMINAL
  COMMENT "Running Tapeline benchmarks")

# Beautifier metrics on the tuning subjects of the real stroke data (not part of `bench`).
add_executable(stroke_metrics stroke_metrics.cpp)
target_include_directories(stroke_metrics PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(stroke_metrics PRIVATE TAPELINE_STROKE_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data/strokes")
target_link_libraries(stroke_metrics PRIVATE tapeline::geometry nlohmann_json::nlohmann_json tapeline::warnings)

# Feature-extraction figures on generated panels (not part of `bench`).
add_executable(feature_metrics feature_metrics.cpp)
target_include_directories(feature_metrics PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(feature_metrics PRIVATE tapeline::geometry tapeline::warnings)
