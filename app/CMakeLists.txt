# The tapeline executable: the only target that links everything.
add_executable(tapeline
  main.cpp
  scene.cpp
  viewer.cpp
  pen_commands.cpp
  sketch_commands.cpp)
target_link_libraries(tapeline PRIVATE
  tapeline::geometry tapeline::engine tapeline::input glfw
  CLI11::CLI11 nlohmann_json::nlohmann_json tapeline::warnings)
