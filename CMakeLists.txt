cmake_minimum_required(VERSION 3.25)
project(ivpf_arm
  VERSION 0.1.0
  DESCRIPTION "Improved velocity potential field controller for the Kinova J2N6S200 over CANopen"
  LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(IVPF_BUILD_TESTS "Build the CppUTest suites" ON)
option(IVPF_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(IVPF_BUILD_SIM "Build the host simulator (needs OMPL, yaml-cpp, CLI11)" ON)
option(IVPF_BUILD_ORACLES "Build the oracle suites against FCL and KDL (label oracle)" ON)
option(IVPF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IVPF_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; preset fuzz, scripts/fuzz)" OFF)
option(IVPF_STACK_USAGE "Write each object's per-function stack use (-fstack-usage .su files)" OFF)

include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)
include(cmake/Testing.cmake)
include(cmake/Version.cmake)

if(IVPF_SANITIZE)
  # -O1, as AddressSanitizer's documentation advises: at -O0 Eigen's expression templates are not
  # inlined and the planner and QP suites run 100x slower than in the default build (the route
  # suite exceeded its 300 s); assertions stay on (Debug: no NDEBUG).
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(IVPF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IVPF_FUZZ needs clang (libFuzzer): use the fuzz preset")
  endif()
  # Coverage instrumentation and sanitizers on every object; -fsanitize=fuzzer (libFuzzer's main)
  # only on the fuzz executables.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(IVPF_STACK_USAGE)
  # GCC writes <object>.su (frame sizes) and <object>.ci (call graph with frame sizes) beside each
  # object; scripts/size-report reads them.
  add_compile_options(-fstack-usage -fcallgraph-info=su)
endif()

add_subdirectory(kinematics)
add_subdirectory(ivpf)
add_subdirectory(hal)
add_subdirectory(can)
add_subdirectory(firmware)
if(IVPF_BUILD_SIM)
  add_subdirectory(sim_host)
endif()
include(cmake/Packaging.cmake)  # install rules and CPack DEB of ivpf-fw (docs/deploy.md)
if(IVPF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IVPF_FUZZ AND NOT IVPF_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
