# firmware::ctl: ivpf-ctl, the operator's client of the command socket (docs/operate.md). The
# library is the whole tool (run_ctl), so the tests run it in process; CLI11 like the other tools,
# yaml-cpp for `queue FILE`.
if(NOT TARGET yaml-cpp)
  find_package(yaml-cpp QUIET)
endif()
if(NOT TARGET CLI11::CLI11 OR NOT TARGET yaml-cpp)
  message(STATUS "firmware: CLI11 or yaml-cpp not found, ivpf-ctl not built")
  return()
endif()
ivpf_library(firmware_ctl ALIAS firmware::ctl
  SOURCES src/ctl.cpp
  PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
add_executable(ivpf-ctl src/main.cpp)
target_link_libraries(ivpf-ctl PRIVATE firmware::ctl)
ivpf_strict(ivpf-ctl)
