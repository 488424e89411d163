ivpf_add_test(NAME test_ivpf_fields SOURCES test_fields.cpp test_repulsive_gradient.cpp LIBS ivpf::field)
ivpf_add_test(NAME test_ivpf_dls SOURCES test_dls.cpp LIBS ivpf::field)
ivpf_add_test(NAME test_ivpf_controller SOURCES test_controller.cpp test_local_minimum.cpp LIBS ivpf::field)
