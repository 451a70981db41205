# Readers of every input format (writers are in exporter/). Third-party types (OpenMesh, CGAL,
# tinygltf, Draco) stay in the .cpp files.
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)
find_package(draco REQUIRED)

# tinygltf (with Draco decoding) and stb, compiled once for the glTF reader here and the writer
# in exporter/. Debian's libtinygltf.so is not linked because libdraco.so exports its own, older
# tinygltf and stb symbols.
add_library(glovebake_tinygltf STATIC tinygltf_impl.cpp)
target_include_directories(glovebake_tinygltf SYSTEM PUBLIC /usr/include/stb)  # libstb-dev
target_include_directories(glovebake_tinygltf PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(glovebake_tinygltf PUBLIC draco::draco nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake_tinygltf)

add_library(glovebake_importers STATIC
  # rig, examples, glove CSV, the model file
  read_glove_csv.cpp
  read_hand.cpp
  read_marker_map.cpp
  read_renames.cpp
  read_sensor_map.cpp
  read_model.cpp
  # markers: TRC, CSV, C3D
  read_c3d.cpp
  read_marker_csv.cpp
  read_markers.cpp
  read_trc.cpp
  read_root.cpp
  read_camera.cpp
  # meshes: OpenMesh readers (the bytes checked first), CGAL checks
  check_mesh.cpp
  check_mesh_file.cpp
  read_mesh.cpp
  # glTF, for round trips (our own files back, as a viewer would read them) and validation
  read_gltf_motion.cpp
  validate_gltf.cpp
  # a .glb's header and JSON only, without its buffer (glovebake view)
  read_glb_info.cpp
)
add_library(glovebake::importers ALIAS glovebake_importers)
target_link_libraries(glovebake_importers PUBLIC glovebake::core glovebake::posing PRIVATE nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake_importers)
# meshes: OpenMesh for reading/writing, CGAL (header-only) for check_mesh.cpp
target_link_libraries(glovebake_importers PRIVATE OpenMeshCore CGAL::CGAL glovebake_tinygltf)
