# The distance engine's suites.
ivpf_add_test(NAME test_geometry_distance SOURCES test_distance.cpp LIBS ivpf::geometry)
