# tapeline::geometry — the geometry stages, one library per room, in the order of the data flow
# (../shared/ARCHITECTURE.md). Each room links only the rooms above it in this list; none links Vulkan,
# ImGui, GLFW or libusb, so an include of engine/, input/ or app/ from here fails to compile.
#   core      the imaging plane (the value type every stage shares), message formatting
#   mesh      PanelMesh, mesh files with validation and repair, the panel generator
#   features  feature-curve extraction (exact and scan paths), CAD import, projection, closest point
#   sketch    stroke preparation, primitive fits, beautification, the strokes / candidates JSON
#   scissor   the cut: visibility index, planning, embedding, refinement, separation, move-out
add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(features)
add_subdirectory(sketch)
add_subdirectory(scissor)

# Every room at once, for the app, the tests and the benchmarks.
add_library(tapeline_geometry INTERFACE)
add_library(tapeline::geometry ALIAS tapeline_geometry)
target_link_libraries(tapeline_geometry INTERFACE tapeline::geometry_core tapeline::geometry_mesh
  tapeline::geometry_features tapeline::geometry_sketch tapeline::geometry_scissor)
