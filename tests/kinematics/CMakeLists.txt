# Kinematics suites. The orocos-KDL chain built from the URDF (urdf_chain.hpp) is a test-only
# oracle; orocos_kdl's config file gives a library name and include dirs, no imported target.
add_library(kinematics_kdl_oracle INTERFACE)
target_include_directories(kinematics_kdl_oracle INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(kinematics_kdl_oracle SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(kinematics_kdl_oracle INTERFACE ${orocos_kdl_LIBRARIES} ivpf::kinematics)

# FK and Jacobians against the independent URDF chain evaluated by KDL.
ivpf_add_test(NAME kinematics_kdl_oracle_test
  SOURCES test_fk_kdl.cpp test_jacobian_kdl.cpp
  LIBS kinematics_kdl_oracle
  LABELS oracle)

# Finite differences, orientation helpers, model sanity.
ivpf_add_test(NAME kinematics_unit_test
  SOURCES test_jacobian_fd.cpp test_orientation.cpp
  LIBS kinematics_kdl_oracle)
