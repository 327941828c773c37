# tapeline::geometry — meshes, strokes, feature curves, projection, scissoring.
# Depends on GLM, OpenMesh, Eigen (and header-only JSON / expected) only: no Vulkan, ImGui, GLFW or libusb.
add_library(tapeline_geometry
  src/imaging_plane.cpp
  src/mesh.cpp
  src/mesh_io.cpp
  src/panel_generator.cpp
  src/scissor.cpp
  src/stroke.cpp
  src/primitive_fit.cpp
  src/beautify.cpp
  src/stroke_io.cpp
  src/feature_curves.cpp)
add_library(tapeline::geometry ALIAS tapeline_geometry)
target_include_directories(tapeline_geometry PUBLIC include)
target_compile_definitions(tapeline_geometry PUBLIC _USE_MATH_DEFINES)
target_link_libraries(tapeline_geometry
  PUBLIC OpenMeshCore glm::glm tl::expected Eigen3::Eigen Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json tapeline::warnings)
