# hal: the interfaces the firmware needs from the world (the ports), and in-memory implementations;
# base/ holds the base types every room uses, config/ the one typed YAML reader.
add_subdirectory(base)
add_library(hal STATIC src/hal.cpp)
add_library(ivpf::hal ALIAS hal)
target_include_directories(hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hal PUBLIC hal::base)
ivpf_strict(hal)
ivpf_cycle_path(hal)
add_subdirectory(config)
