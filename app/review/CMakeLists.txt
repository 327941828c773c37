# tapeline::review — the review app (app.hpp): the document's derived state, the App object with its commands,
# undo and ImGui panel, and its two front-ends (the window and the headless replay). The only library that links
# geometry, engine, input, GLFW and ImGui together.
add_library(tapeline_review
  feature_set.cpp
  derived_state.cpp
  app.cpp
  mesh_file.cpp
  app_view.cpp
  app_panel.cpp
  replay_front_end.cpp
  window_front_end.cpp
  export_document.cpp
  recovery.cpp
  background_change.cpp)
add_library(tapeline::review ALIAS tapeline_review)
target_include_directories(tapeline_review PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(tapeline_review
  PUBLIC tapeline::document tapeline::geometry tapeline::engine tapeline::input
  PRIVATE PkgConfig::IMGUI Vulkan::Vulkan glfw nlohmann_json::nlohmann_json tapeline::warnings)
