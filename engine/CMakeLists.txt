# tapeline::engine — Vulkan renderer (and Dear ImGui's Vulkan backend for the app's UI layer). Knows nothing of
# OpenMesh, the document or devices.
add_library(tapeline_engine
  src/vk_context.cpp
  src/renderer.cpp
  src/camera.cpp
  src/png.cpp
  src/imgui_layer.cpp)
add_library(tapeline::engine ALIAS tapeline_engine)
target_include_directories(tapeline_engine PUBLIC include PRIVATE src)
target_compile_definitions(tapeline_engine PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE)
target_link_libraries(tapeline_engine
  PUBLIC glm::glm tl::expected
  PRIVATE PkgConfig::IMGUI Vulkan::Vulkan tapeline::shaders PkgConfig::STB tapeline::warnings)
