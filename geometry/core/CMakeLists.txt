# tapeline::geometry_core — the imaging plane, message formatting, atomic text files. Depends on GLM and tl::expected only.
add_library(tapeline_geometry_core src/imaging_plane.cpp src/atomic_file.cpp)
add_library(tapeline::geometry_core ALIAS tapeline_geometry_core)
target_include_directories(tapeline_geometry_core PUBLIC include)
target_compile_definitions(tapeline_geometry_core PUBLIC _USE_MATH_DEFINES)
target_link_libraries(tapeline_geometry_core PUBLIC glm::glm tl::expected PRIVATE tapeline::warnings)
