# kinematics_meshes: Kinova's link meshes against the collision bodies (binary STL reader, the URDF
# chain of kinova_description, the enclosure measure, body fitting) and the ivpf-fit-bodies tool.
# A tool library: it allocates and reads files, and nothing on the control cycle links it.
ivpf_library(kinematics_meshes ALIAS ivpf::kinematics_meshes
  SOURCES src/stl.cpp src/urdf.cpp src/bodies.cpp src/enclosure.cpp
  PUBLIC ivpf::kinematics ivpf::hal)
