// The app window: the panel (and its curves) in a real Vulkan swapchain, orbit/driver views.
#pragma once

#include "scene.hpp"

#include <string>

namespace tapeline::app {

struct ViewerArgs {
  std::string mesh;
  MeshFileArgs file;  // the mesh file's unit and repairs
  std::string curves;
  int frames = 0;          // > 0: present this many frames, then exit (tests, demos)
  std::string screenshot;  // when set: write the last frame to this PNG on exit
  bool validation = false;
  bool wireframe = false;
};

// Returns the process exit status; errors are printed as one line.
int run_viewer(const ViewerArgs& args);

}  // namespace tapeline::app
