# tapeline::geometry_mesh — PanelMesh, mesh files (validation, repair), the panel generator with ground truth.
add_library(tapeline_geometry_mesh
  src/mesh.cpp
  src/mesh_io.cpp
  src/mesh_file_checks.cpp
  src/off_reader.cpp
  src/mesh_repair.cpp
  src/text_mesh_writer.cpp
  src/text_vertices.cpp
  src/panel_generator.cpp
  src/level_set_cut.cpp
  src/visibility_index.cpp)
add_library(tapeline::geometry_mesh ALIAS tapeline_geometry_mesh)
target_include_directories(tapeline_geometry_mesh PUBLIC include)
target_link_libraries(tapeline_geometry_mesh
  PUBLIC tapeline::geometry_core OpenMeshCore
  PRIVATE nlohmann_json::nlohmann_json tapeline::warnings)
