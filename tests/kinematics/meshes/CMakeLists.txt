# Kinova's meshes against the bodies: the STL reader (always), the URDF placement and the enclosure
# (skipped, loudly, where ${IVPF_MESHES_DIR} is absent: ctest reports them "Skipped"). The enclosure
# takes minutes (label slow: not in the asan and aarch64 stages).
ivpf_add_test(NAME kinematics_meshes_reader_test
  SOURCES test_meshes.cpp
  LIBS ivpf::kinematics_meshes
  ARGS -g StlReader -g UrdfPlacement)
target_compile_definitions(kinematics_meshes_reader_test PRIVATE IVPF_MESHES_DIR="${IVPF_MESHES_DIR}")
add_test(NAME kinematics_meshes_enclosure_test COMMAND kinematics_meshes_reader_test -v -g Enclosure)
set_tests_properties(kinematics_meshes_enclosure_test PROPERTIES LABELS "oracle;slow" TIMEOUT 900
  SKIP_REGULAR_EXPRESSION "SKIPPED: Kinova's meshes are absent")
