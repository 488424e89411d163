# ivpf::safety: the safety layer under the field (SafetyFilter), its QP and the QP's factorisation.
ivpf_library(ivpf_safety ALIAS ivpf::safety CYCLE_PATH
  SOURCES src/safety_filter.cpp src/qp.cpp src/qp_factor.cpp
  PUBLIC ivpf::field)
