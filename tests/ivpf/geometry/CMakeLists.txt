# The distance engine's suites.
ivpf_add_test(NAME test_ivpf_geometry_distance SOURCES test_distance.cpp test_closed_forms.cpp LIBS ivpf::geometry)

# 100k random pairs per shape pair against the independent oracles and FCL 0.7 (test-only).
# Not built without IVPF_BUILD_ORACLES (the aarch64 cross build has no arm64 FCL).
if(TARGET fcl)
  ivpf_add_test(NAME test_ivpf_geometry_oracle SOURCES test_distance_oracle.cpp
    LIBS ivpf::geometry fcl LABELS oracle)
endif()

# Penetration depth: our EPA vs libccd MPR against exact depths (prints the error distribution).
ivpf_add_test(NAME test_ivpf_geometry_penetration SOURCES test_penetration.cpp LIBS ivpf::geometry)
