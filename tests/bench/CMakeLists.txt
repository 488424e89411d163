# Benchmarks (Google Benchmark). Each also runs briefly under ctest (label bench) so it cannot rot;
# run the executable directly for real numbers.
if(TARGET kinematics_kdl_oracle)
  add_executable(bench_kinematics bench_kinematics.cpp)
  target_link_libraries(bench_kinematics PRIVATE kinematics_kdl_oracle benchmark::benchmark)
  ivpf_strict(bench_kinematics)
  add_test(NAME bench_kinematics_smoke COMMAND bench_kinematics --benchmark_min_time=0.01)
  set_tests_properties(bench_kinematics_smoke PROPERTIES LABELS bench TIMEOUT 120
    PASS_REGULAR_EXPRESSION "kdl/ours ratio = [0-9]")
endif()

# Distance engine vs FCL 0.7 and libccd.
if(TARGET ivpf::geometry AND TARGET fcl)
  add_executable(bench_distance bench_distance.cpp)
  target_include_directories(bench_distance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../ivpf/geometry)
  target_link_libraries(bench_distance PRIVATE ivpf::geometry fcl benchmark::benchmark)
  ivpf_strict(bench_distance)
  add_test(NAME bench_distance_smoke COMMAND bench_distance --benchmark_min_time=0.01)
  set_tests_properties(bench_distance_smoke PROPERTIES LABELS bench TIMEOUT 120
    PASS_REGULAR_EXPRESSION "capsule-box fcl/ours ratio = [0-9]")
endif()

# The controller step and its breakdown, with the plain VPF step as the anchor.
if(TARGET ivpf::ivpf)
  add_executable(bench_ivpf bench_ivpf.cpp)
  target_link_libraries(bench_ivpf PRIVATE ivpf::ivpf benchmark::benchmark)
  ivpf_strict(bench_ivpf)
  add_test(NAME bench_ivpf_smoke COMMAND bench_ivpf --benchmark_min_time=0.01)
  set_tests_properties(bench_ivpf_smoke PROPERTIES LABELS bench TIMEOUT 120
    PASS_REGULAR_EXPRESSION "ivpf/vpf ratio = [0-9]")
endif()

# The firmware's whole cycle (field + safety layer + monitor) beside its parts.
if(TARGET firmware_cycle)
  add_executable(bench_cycle bench_cycle.cpp)
  target_link_libraries(bench_cycle PRIVATE firmware::cycle benchmark::benchmark)
  ivpf_strict(bench_cycle)
  add_test(NAME bench_cycle_smoke COMMAND bench_cycle --benchmark_min_time=0.01)
  set_tests_properties(bench_cycle_smoke PROPERTIES LABELS bench TIMEOUT 120
    PASS_REGULAR_EXPRESSION "crowded full-cycle/field-step ratio = [0-9]")
endif()

# The safety layer's QP, with the unconstrained LLT solve of the same problems as the anchor.
if(TARGET ivpf::ivpf)
  add_executable(bench_qp bench_qp.cpp)
  target_link_libraries(bench_qp PRIVATE ivpf::ivpf benchmark::benchmark)
  ivpf_strict(bench_qp)
  add_test(NAME bench_qp_smoke COMMAND bench_qp --benchmark_min_time=0.01 --benchmark_repetitions=2)
  set_tests_properties(bench_qp_smoke PROPERTIES LABELS bench TIMEOUT 120
    PASS_REGULAR_EXPRESSION "qp/llt ratio = [0-9]")
endif()
