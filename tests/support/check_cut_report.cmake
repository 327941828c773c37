# Fails unless the cut report has every field the issue names (CMake's JSON parser: string(JSON)).
file(READ "${REPORT}" text)
foreach(path "before;faces" "before;vertices" "before;area_mm2" "panel;faces" "panel;vertices" "panel;area_mm2"
             "subpanel;faces" "subpanel;vertices" "subpanel;area_mm2" "subpanel;boundary_loops" "average_normal"
             "smallest_new_angle_deg" "largest_snap_mm" "snap_max_mm" "min_angle_deg" "faces_under_min_angle"
             "tight_spots" "cut_ms" "index_build_ms")
  string(JSON value ERROR_VARIABLE err GET "${text}" ${path})
  if(err)
    message(FATAL_ERROR "report.json lacks ${path}: ${err}")
  endif()
endforeach()
string(JSON loops GET "${text}" subpanel boundary_loops)
if(NOT loops EQUAL 1)
  message(FATAL_ERROR "sub-panel has ${loops} boundary loops, expected 1")
endif()
message(STATUS "report.json has every field")
