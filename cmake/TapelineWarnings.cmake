# tapeline::warnings — the warning set every Tapeline target builds with.
add_library(tapeline_warnings INTERFACE)
add_library(tapeline::warnings ALIAS tapeline_warnings)
target_compile_options(tapeline_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  # Options structs are filled with designated initializers that name only what differs from the
  # defaults (scissor(mesh, loop, {.snap_tolerance = ...})); GCC would warn on every omitted field.
  -Wno-missing-field-initializers)
if(TAPELINE_WERROR)
  target_compile_options(tapeline_warnings INTERFACE -Werror)
endif()
