# Fuzz targets for every decoder of outside input (docs/reliability.md). One source per target,
# each defining LLVMFuzzerTestOneInput; built two ways:
#   IVPF_FUZZ=ON (preset fuzz, clang):  fuzz_<name>, libFuzzer + ASan + UBSan, run by scripts/fuzz
#   ordinary builds (GCC, tests on):     fuzz_replay_<name>, ctest test replaying the committed
#                                        corpus/<name>/ and every crash kept in regressions/<name>/
set(IVPF_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

if(NOT TARGET yaml-cpp)
  find_package(yaml-cpp QUIET)
endif()

# The scenario parser without the rest of the simulator (no OMPL): its own small library when
# sim_world is not built.
if(TARGET sim_world)
  set(IVPF_FUZZ_SCENARIO_LIB sim_world)
elseif(TARGET yaml-cpp AND TARGET ivpf::ivpf AND TARGET firmware_config AND EXISTS ${PROJECT_SOURCE_DIR}/sim_host/world/src/scenario.cpp)
  # The parameter sections go through the firmware's reader (firmware/config/parameter_yaml.hpp).
  add_library(fuzz_scenario_parser STATIC ${PROJECT_SOURCE_DIR}/sim_host/world/src/scenario.cpp)
  target_include_directories(fuzz_scenario_parser PUBLIC ${PROJECT_SOURCE_DIR}/sim_host/world/include)
  target_link_libraries(fuzz_scenario_parser PUBLIC ivpf::ivpf PRIVATE firmware::config hal::config yaml-cpp)
  ivpf_strict(fuzz_scenario_parser)
  set(IVPF_FUZZ_SCENARIO_LIB fuzz_scenario_parser)
endif()

# ivpf_fuzz_target(name lib...)
function(ivpf_fuzz_target name)
  if(IVPF_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(exe fuzz_${name})
  else()
    add_executable(fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
    set(exe fuzz_replay_${name})
    set(inputs ${IVPF_FUZZ_DIR}/corpus/${name})
    if(EXISTS ${IVPF_FUZZ_DIR}/regressions/${name})
      list(APPEND inputs ${IVPF_FUZZ_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay_${name} COMMAND ${exe} ${inputs})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS "unit;fuzz" TIMEOUT 300)
  endif()
  target_include_directories(${exe} PRIVATE ${IVPF_FUZZ_DIR})
  target_link_libraries(${exe} PRIVATE ${ARGN})
  ivpf_strict(${exe})
  set_property(GLOBAL APPEND PROPERTY IVPF_FUZZ_TARGETS ${name})
endfunction()

ivpf_fuzz_target(can_frames ivpf::can_protocol)
ivpf_fuzz_target(candump ivpf::can_protocol)
ivpf_fuzz_target(can_master ivpf::can_master)
if(TARGET ivpf::geometry)
  ivpf_fuzz_target(distance ivpf::geometry)
endif()
if(IVPF_FUZZ_SCENARIO_LIB)
  ivpf_fuzz_target(scenario ${IVPF_FUZZ_SCENARIO_LIB})
endif()
if(TARGET firmware_config)
  ivpf_fuzz_target(firmware_config firmware::config)
endif()
if(TARGET firmware_command)
  ivpf_fuzz_target(command firmware::command)
endif()

get_property(targets GLOBAL PROPERTY IVPF_FUZZ_TARGETS)
message(STATUS "fuzz targets: ${targets}")
