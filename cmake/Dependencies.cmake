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
  find_package(orocos_kdl REQUIRED)   # test oracle (the URDF chain), also used by test_kinematics
  if(IVPF_BUILD_ORACLES)
    find_package(fcl 0.7 REQUIRED)     # test oracle only
  endif()
endif()
if(IVPF_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
# ivpf-fw's command socket (firmware/command/, docs/operate.md): header-only, also on the target.
find_package(nlohmann_json 3 QUIET)
find_package(CLI11 QUIET)  # ivpf-ctl (firmware/ctl/), and the host tools below
if(IVPF_BUILD_SIM)
  find_package(yaml-cpp REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(ompl REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)  # the host tools' JSON (results, sweep files)
endif()

# The firmware's configuration parser needs yaml-cpp on the target too. Debian 12's
# libyaml-cpp-dev is not Multi-Arch: same (installing libyaml-cpp-dev:arm64 removes the host's), so
# the cross build takes the host's headers (arch-independent, same version) and links the arm64
# runtime library of libyaml-cpp0.7:arm64 (Multi-Arch: same; scripts/install-deps --cross).
if(CMAKE_CROSSCOMPILING AND NOT TARGET yaml-cpp)
  find_library(IVPF_YAML_CPP_LIBRARY NAMES libyaml-cpp.so.0.7 yaml-cpp)
  find_path(IVPF_YAML_CPP_INCLUDE_DIR yaml-cpp/yaml.h)
  if(IVPF_YAML_CPP_LIBRARY AND IVPF_YAML_CPP_INCLUDE_DIR)
    add_library(yaml-cpp SHARED IMPORTED)
    set_target_properties(yaml-cpp PROPERTIES
      IMPORTED_LOCATION ${IVPF_YAML_CPP_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${IVPF_YAML_CPP_INCLUDE_DIR})
  endif()
endif()

# In a directory's CMakeLists.txt: unless `target` exists, say `text` at `level` (STATUS, WARNING)
# and skip the rest of the directory. A macro, so that its return() leaves the calling directory.
#   ivpf_require_target(target level text)
macro(ivpf_require_target target level text)
  if(NOT TARGET ${target})
    message(${level} "${text}")
    return()
  endif()
endmacro()
