# glTF 2.0 writer (plain or KHR_draco_mesh_compression) and the reader used by round-trip checks.
# tinygltf is compiled here, in tinygltf_impl.cpp only: Debian's libtinygltf.so is not linked
# because libdraco.so exports its own, older tinygltf and stb symbols.
find_package(draco REQUIRED)

add_library(glovebake_exporter STATIC
  encode_draco_primitive.cpp
  estimate_pivots.cpp
  read_gltf_motion.cpp
  tinygltf_impl.cpp
  write_gltf.cpp
)
add_library(glovebake::exporter ALIAS glovebake_exporter)
target_link_libraries(glovebake_exporter
  PUBLIC glovebake::core
  PRIVATE draco::draco nlohmann_json::nlohmann_json)
# tiny_gltf.h includes <stb_image.h> and <stb_image_write.h> (libstb-dev, /usr/include/stb).
target_include_directories(glovebake_exporter SYSTEM PRIVATE /usr/include/stb)
glovebake_defaults(glovebake_exporter)

# Blender's glTF importer decodes Draco through libextern_draco.so, which Debian does not ship.
add_subdirectory(blender_draco)
