cmake_minimum_required(VERSION 3.25)
project(tapeline VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are not allowed: run cmake -S . -B build (remove CMakeCache.txt and CMakeFiles/ first).")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(TAPELINE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(TAPELINE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TAPELINE_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(TAPELINE_TESTS "Build the tests" ON)
option(TAPELINE_BENCH "Build the benchmarks" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(TapelineWarnings)
include(TapelineSanitizers)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(glm REQUIRED)
find_package(tl-expected REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glfw3 3.3 REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

if(TAPELINE_FUZZ)
  # Instrument our libraries for coverage; the targets link -fsanitize=fuzzer themselves.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(geometry)
add_subdirectory(input)
add_subdirectory(app/document)
if(TAPELINE_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(app)

# Large panels for benchmarks and scale tests, generated on demand (not committed): cmake --build build --target panels
add_custom_target(panels
  COMMAND tapeline generate-panel --faces 1000000 --out ${CMAKE_BINARY_DIR}/panels/cad_1m
  COMMAND tapeline generate-panel --faces 4000000 --out ${CMAKE_BINARY_DIR}/panels/cad_4m
  COMMAND tapeline generate-panel --faces 1000000 --triangulation scan --scan-noise 0.05 --out ${CMAKE_BINARY_DIR}/panels/scan_1m
  DEPENDS tapeline
  COMMENT "Generating 1M and 4M-face panels into ${CMAKE_BINARY_DIR}/panels")

if(TAPELINE_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TAPELINE_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
