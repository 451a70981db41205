# Writers of every output format: glTF 2.0 (plain or KHR_draco_mesh_compression), markers (TRC,
# CSV), meshes (PLY/OBJ/STL/OFF through OpenMesh), glove CSV, the model file (plots: plot/).
# tinygltf is compiled once, in importers/ (glovebake_tinygltf); the glTF writer validates its model with
# importers/validate_gltf.cpp, the pass that also checks files read back.
find_package(draco REQUIRED)
find_package(OpenMesh REQUIRED)

add_library(glovebake_exporter STATIC
  encode_draco_primitive.cpp
  estimate_pivots.cpp
  node_keys.cpp
  # glTF: write_gltf.cpp orchestrates one writer per object kind (gltf_*.cpp)
  gltf_animation.cpp
  gltf_buffer.cpp
  gltf_container.cpp
  gltf_meshes.cpp
  gltf_nodes.cpp
  write_gltf.cpp
  write_examples.cpp
  write_hand.cpp
  write_glove_csv.cpp
  write_markers.cpp
  write_mesh.cpp
  write_model.cpp
  blender_script.cpp
)
add_library(glovebake::exporter ALIAS glovebake_exporter)
# blender_import.py is compiled in (blender_script.h), so the program prints the script that
# matches the files it writes; editing the script re-runs CMake.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/blender_import.py GLOVEBAKE_BLENDER_IMPORT_SCRIPT)
configure_file(blender_import_script.inc.in ${CMAKE_CURRENT_BINARY_DIR}/blender_import_script.inc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/blender_import.py)
target_include_directories(glovebake_exporter PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(glovebake_exporter
  PUBLIC glovebake::core glovebake::posing
  PRIVATE glovebake::importers glovebake_tinygltf draco::draco nlohmann_json::nlohmann_json OpenMeshCore)
glovebake_defaults(glovebake_exporter)

# Blender's glTF importer decodes Draco through libextern_draco.so, which Debian does not ship.
add_subdirectory(blender_draco)
