# tapeline::geometry_features — feature curves: extraction, CAD import, projection, closest point.
add_library(tapeline_geometry_features
  src/extract_feature_curves.cpp
  src/face_tables.cpp
  src/exact_fillet_refinement.cpp
  src/exact_path.cpp
  src/join_facing_ends.cpp
  src/scan_path.cpp
  src/cross_section.cpp
  src/section_fit.cpp
  src/refined_curves.cpp
  src/chains.cpp
  src/crease_chains.cpp
  src/sharp_support.cpp
  src/finish_curves.cpp
  src/closest_point.cpp
  src/import_feature_curves.cpp
  src/project_curves.cpp)
add_library(tapeline::geometry_features ALIAS tapeline_geometry_features)
target_include_directories(tapeline_geometry_features PUBLIC include)
target_link_libraries(tapeline_geometry_features
  PUBLIC tapeline::geometry_mesh Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json tapeline::warnings)
