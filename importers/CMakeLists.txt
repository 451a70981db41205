# Readers of every input format. Third-party types (OpenMesh, CGAL) stay in the .cpp files.
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)

add_library(glovebake_importers STATIC
  # rig, examples, glove CSV
  model_file.cpp
  read_glove_csv.cpp
  read_hand.cpp
  write_glove_csv.cpp
  # markers: TRC, CSV, C3D
  read_c3d.cpp
  read_marker_csv.cpp
  read_markers.cpp
  read_trc.cpp
  write_markers.cpp
  # meshes: OpenMesh readers (the bytes checked first), CGAL checks
  check_mesh.cpp
  check_mesh_file.cpp
  read_mesh.cpp
  write_mesh.cpp
)
add_library(glovebake::importers ALIAS glovebake_importers)
target_link_libraries(glovebake_importers PUBLIC glovebake::core glovebake::posing PRIVATE nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake_importers)
# meshes: OpenMesh for reading/writing, CGAL (header-only) for check_mesh.cpp
target_link_libraries(glovebake_importers PRIVATE OpenMeshCore CGAL::CGAL)
