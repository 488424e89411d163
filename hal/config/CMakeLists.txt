# hal::config: the one typed YAML reader of every configuration file (start-up only, never on
# the cycle path). Built where yaml-cpp is found.
if(NOT TARGET yaml-cpp)
  find_package(yaml-cpp QUIET)
endif()
if(TARGET yaml-cpp)
  add_library(hal_config STATIC src/reader.cpp)
  add_library(hal::config ALIAS hal_config)
  target_include_directories(hal_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hal_config PUBLIC hal yaml-cpp)
  ivpf_strict(hal_config)
endif()
