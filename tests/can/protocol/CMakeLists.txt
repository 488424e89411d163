# can/protocol: the codecs, the PDO mapping, the candump format, the SDO frames.
ivpf_add_test(NAME test_can_protocol_codecs SOURCES test_codecs.cpp LIBS ivpf::can_protocol)
ivpf_add_test(NAME test_can_protocol_sdo_frames SOURCES test_sdo_frames.cpp LIBS ivpf::can_protocol)
