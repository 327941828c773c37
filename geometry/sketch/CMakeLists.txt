# tapeline::geometry_sketch — strokes: preparation, primitive fits, beautification, strokes / candidates JSON.
add_library(tapeline_geometry_sketch
  src/stroke.cpp
  src/primitive_fit.cpp
  src/beautify.cpp
  src/segmentation.cpp
  src/composite.cpp
  src/score_candidate.cpp
  src/stroke_io.cpp
  src/planar_curve.cpp
  src/offset_curve.cpp
  src/piece_geometry.cpp
  src/offset_candidates.cpp
  src/tangent_connection.cpp
  src/close_loop.cpp
  src/project_loop.cpp
  src/visible_targets.cpp
  src/candidate_curve.cpp
  src/sketch_state.cpp)
add_library(tapeline::geometry_sketch ALIAS tapeline_geometry_sketch)
target_include_directories(tapeline_geometry_sketch PUBLIC include)
target_link_libraries(tapeline_geometry_sketch
  PUBLIC tapeline::geometry_core tapeline::geometry_mesh tapeline::geometry_features
  PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json tapeline::warnings)
