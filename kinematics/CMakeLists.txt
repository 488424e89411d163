ivpf_library(kinematics ALIAS ivpf::kinematics CYCLE_PATH
  SOURCES src/model.cpp src/forward_kinematics.cpp src/orientation.cpp
  PUBLIC Eigen3::Eigen)
add_subdirectory(meshes)  # tools beside the model (not on the cycle path): kinematics/meshes/CMakeLists.txt
