# tapeline::document — the review app's document (what a session holds), its session file, the replay's events
# file and the list of the app's named commands. Plain data and JSON: no Vulkan, no ImGui, no window, so the
# fuzz build links it.
add_library(tapeline_document
  src/document.cpp
  src/session_io.cpp
  src/events.cpp
  src/sha256.cpp)
add_library(tapeline::document ALIAS tapeline_document)
target_include_directories(tapeline_document PUBLIC include)
target_link_libraries(tapeline_document
  PUBLIC tapeline::geometry_core tapeline::geometry_sketch tl::expected glm::glm
  PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto tapeline::warnings)
