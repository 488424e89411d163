# firmware::app: the service side of ivpf-fw (sd_notify's protocol against a socket bound in the
# test, the journal stream test, the CAN interface check).
ivpf_add_test(NAME test_firmware_app SOURCES test_service.cpp LIBS firmware::app)
