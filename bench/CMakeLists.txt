# Benchmarks (Google Benchmark). `cmake --build build --target bench` builds and runs them, printing a table.
add_executable(tapeline_bench bench_main.cpp)
target_compile_definitions(tapeline_bench PRIVATE TAPELINE_BENCH_DATA_DIR="${CMAKE_BINARY_DIR}/bench-data"
  TAPELINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(tapeline_bench PRIVATE tapeline::geometry tapeline::engine tapeline::input benchmark::benchmark tapeline::warnings)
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
