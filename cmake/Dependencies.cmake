# Dependencies, found the way their Debian packages intend. scripts/install-deps installs them.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
find_package(Threads REQUIRED)

if(IVPF_BUILD_TESTS)
  # Debian 12's CppUTestConfig.cmake (4.0-2) computes its prefix one level too high (/usr/lib/include)
  # and aborts configuration, so CppUTest comes in through its pkg-config file, which is right.
  pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)
  if(NOT TARGET CppUTest)
    add_library(CppUTest INTERFACE IMPORTED)
    target_link_libraries(CppUTest INTERFACE PkgConfig::CPPUTEST)
  endif()
  find_package(orocos_kdl REQUIRED)   # test oracle only
  find_package(fcl 0.7 REQUIRED)       # test oracle only
endif()
if(IVPF_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
if(IVPF_BUILD_SIM)
  find_package(yaml-cpp REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(ompl REQUIRED)
endif()
