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
option(IVPF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)
include(cmake/Testing.cmake)

if(IVPF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(kinematics)
add_subdirectory(ivpf)
add_subdirectory(hal)
add_subdirectory(can)
add_subdirectory(firmware)
if(IVPF_BUILD_SIM)
  add_subdirectory(sim_host)
endif()
if(IVPF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
