// tapeline_bench: the benchmarks as their own executable (`cmake --build build --target bench` runs it).
#include "benchmarks.hpp"

int main(int argc, char** argv) { return tapeline::bench::run(argc, argv); }
