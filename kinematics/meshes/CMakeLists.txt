# kinematics_meshes: Kinova's link meshes against the collision bodies (binary STL reader, the URDF
# chain of kinova_description, the enclosure measure, body fitting) and the ivpf-fit-bodies tool.
# A tool library: it allocates and reads files, and nothing on the control cycle links it.
ivpf_library(kinematics_meshes ALIAS ivpf::kinematics_meshes
  SOURCES src/stl.cpp src/urdf.cpp src/bodies.cpp src/enclosure.cpp src/fit.cpp src/report.cpp
          src/fitted_bodies.cpp
  PUBLIC ivpf::kinematics ivpf::hal)

# Kinova's meshes: beside the project by default (../shared/meshes/j2n6s200); a checkout elsewhere
# (a git worktree) sets -DIVPF_MESHES_DIR=... . Never copied into the project.
set(IVPF_MESHES_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes/j2n6s200" CACHE PATH
  "Folder of the J2N6S200's binary STL meshes (kinova_description)")

# The fitting program (prints the fitted bodies as C++ rows and the enclosure table).
add_executable(ivpf-fit-bodies fit_bodies.cpp)
target_link_libraries(ivpf-fit-bodies PRIVATE ivpf::kinematics_meshes)
target_compile_definitions(ivpf-fit-bodies PRIVATE IVPF_MESHES_DIR="${IVPF_MESHES_DIR}")
ivpf_strict(ivpf-fit-bodies)
