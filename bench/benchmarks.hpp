// Tapeline's benchmarks, shared by `tapeline bench` and the `tapeline_bench` executable.
#pragma once

#include "tapeline/geometry/mesh/panel_generator.hpp"

#include <cstddef>

namespace tapeline::bench {

// The generated panel (default design, CAD-like triangulation) of about `faces` faces, made once per process.
const geometry::PanelMesh& generated_panel(std::size_t faces);

// Runs the registered benchmarks with Google Benchmark's command line (argv[0] is the program's name;
// --benchmark_filter=REGEX, --benchmark_list_tests, --benchmark_out=FILE, ...). Returns the exit status:
// 0, or 2 for an argument Google Benchmark does not know (it says which).
int run(int argc, char** argv);

}  // namespace tapeline::bench
