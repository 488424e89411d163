# Kinematics suites. The orocos-KDL chain built from the URDF (urdf_chain.hpp) is a test-only
# oracle; orocos_kdl's config file gives a library name and include dirs, no imported target.
add_library(kinematics_kdl_oracle INTERFACE)
target_include_directories(kinematics_kdl_oracle INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(kinematics_kdl_oracle SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(kinematics_kdl_oracle INTERFACE ${orocos_kdl_LIBRARIES} ivpf::kinematics)

# FK and Jacobians against the independent URDF chain evaluated by KDL.
# (Oracle suites are off in the aarch64 cross build: IVPF_BUILD_ORACLES=OFF.)
if(IVPF_BUILD_ORACLES)
  ivpf_add_test(NAME test_kinematics_kdl_oracle
    SOURCES test_fk_kdl.cpp test_jacobian_kdl.cpp
    LIBS kinematics_kdl_oracle
    LABELS oracle)
endif()

# Finite differences, orientation helpers, model sanity.
ivpf_add_test(NAME test_kinematics
  SOURCES test_jacobian_fd.cpp test_orientation.cpp test_model.cpp
  LIBS kinematics_kdl_oracle)

# FK + all 7 Jacobians under the allocation counter: zero heap.
ivpf_add_test(NAME test_kinematics_alloc
  SOURCES test_alloc.cpp
  LIBS ivpf::kinematics)
target_include_directories(test_kinematics_alloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(meshes)  # Kinova meshes vs the bodies (tests/kinematics/meshes)
