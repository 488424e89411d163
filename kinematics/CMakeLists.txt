add_library(kinematics STATIC
  src/model.cpp
  src/forward_kinematics.cpp
  src/orientation.cpp)
add_library(ivpf::kinematics ALIAS kinematics)
target_include_directories(kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinematics PUBLIC Eigen3::Eigen)
ivpf_strict(kinematics)
ivpf_cycle_path(kinematics)
