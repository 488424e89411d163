# hal: the interfaces the firmware needs from the world, and in-memory implementations.
add_library(hal STATIC src/hal.cpp)
add_library(ivpf::hal ALIAS hal)
target_include_directories(hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
ivpf_strict(hal)
ivpf_cycle_path(hal)
add_subdirectory(config)
