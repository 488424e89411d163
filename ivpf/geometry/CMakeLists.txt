# ivpf::geometry: shapes and signed distances (closed forms, GJK, SAT/EPA penetration).
add_library(ivpf_geometry STATIC
  src/distance.cpp)
add_library(ivpf::geometry ALIAS ivpf_geometry)
target_include_directories(ivpf_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ivpf_geometry PUBLIC Eigen3::Eigen PkgConfig::CCD)
ivpf_strict(ivpf_geometry)
