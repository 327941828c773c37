# tapeline::geometry_scissor — cutting a mesh along a loop drawn on the imaging plane.
add_library(tapeline_geometry_scissor
  src/scissor.cpp
  src/plan_loop.cpp
  src/tight_spots.cpp
  src/embed_loop.cpp
  src/refine_embedding.cpp
  src/separate_region.cpp
  src/scissor_common.cpp
  src/loop_file.cpp
  src/move_region.cpp)
add_library(tapeline::geometry_scissor ALIAS tapeline_geometry_scissor)
target_include_directories(tapeline_geometry_scissor PUBLIC include)
target_link_libraries(tapeline_geometry_scissor
  PUBLIC tapeline::geometry_mesh
  PRIVATE nlohmann_json::nlohmann_json tapeline::warnings)
