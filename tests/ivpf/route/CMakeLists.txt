ivpf_add_test(NAME test_ivpf_route SOURCES test_route.cpp LIBS ivpf::route)
