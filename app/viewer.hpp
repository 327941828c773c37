// The app window: the panel (and its curves) in a real Vulkan swapchain, orbit/driver views.
#pragma once

#include <string>

namespace tapeline::app {

struct ViewerArgs {
  std::string mesh;
  std::string units = "mm";  // the mesh file's unit
  std::string curves;
  int frames = 0;          // > 0: present this many frames, then exit (tests, demos)
  std::string screenshot;  // when set: write the last frame to this PNG on exit
  bool validation = false;
  bool wireframe = false;
};

// Returns the process exit status; errors are printed as one line.
int run_viewer(const ViewerArgs& args);

}  // namespace tapeline::app
