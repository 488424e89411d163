# Kinova's meshes against the bodies: the STL reader (always), the URDF placement and the enclosure
# (skipped, loudly, where ${IVPF_MESHES_DIR} is absent: ctest reports them "Skipped"). The enclosure
# takes minutes (label slow: not in the asan and aarch64 stages).
ivpf_add_test(NAME test_kinematics_meshes
  SOURCES test_meshes.cpp
  LIBS ivpf::kinematics_meshes
  ARGS -g StlReader -g UrdfPlacement -g ModelBodies)
target_compile_definitions(test_kinematics_meshes PRIVATE IVPF_MESHES_DIR="${IVPF_MESHES_DIR}")
add_test(NAME test_kinematics_meshes_enclosure COMMAND test_kinematics_meshes -v -g Enclosure)
set_tests_properties(test_kinematics_meshes_enclosure PROPERTIES LABELS "oracle;slow" TIMEOUT 900
  SKIP_REGULAR_EXPRESSION "SKIPPED: Kinova's meshes are absent")
