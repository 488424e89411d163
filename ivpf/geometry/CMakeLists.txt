# ivpf::geometry: shapes and signed distances (closed forms, GJK, SAT/EPA penetration).
add_library(ivpf_geometry STATIC
  src/distance.cpp
  src/general_path.cpp)
add_library(ivpf::geometry ALIAS ivpf_geometry)
target_include_directories(ivpf_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ivpf_geometry PUBLIC Eigen3::Eigen PkgConfig::CCD ivpf::hal)  # hal::ObstacleShape, hal/base/enum_names.hpp
ivpf_strict(ivpf_geometry)
# The distance engine is the control cycle's hot path: GCC inlines Eigen's fixed-size 3-vector
# expressions through GJK only at -O3 (measured 2-4x faster than -O2 on capsule-box).
target_compile_options(ivpf_geometry PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
