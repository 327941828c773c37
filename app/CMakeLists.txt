# app/document (tapeline::document) is added from the top level (the fuzz build needs it without the rest).
# app/review (tapeline::review): the review app object and its two front-ends; links everything.
add_subdirectory(review)

# The tapeline executable: the command line over every library.
add_executable(tapeline
  main.cpp
  scene.cpp
  viewer.cpp
  pen_commands.cpp
  sketch_commands.cpp)
target_include_directories(tapeline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tapeline PRIVATE
  tapeline::review tapeline::geometry tapeline::engine tapeline::input glfw
  CLI11::CLI11 nlohmann_json::nlohmann_json tapeline::warnings)
