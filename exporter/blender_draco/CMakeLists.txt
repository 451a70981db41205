# libextern_draco.so: the C decoder interface Blender's glTF importer loads through ctypes
# (BLENDER_EXTERN_DRACO_LIBRARY_PATH), built on Debian's libdraco. Used by the Blender tests.
# Not glovebake_defaults(): a plugin for Blender's process must not carry the sanitizers.
add_library(glovebake_blender_draco SHARED blender_draco.cpp)
set_target_properties(glovebake_blender_draco PROPERTIES
  OUTPUT_NAME extern_draco
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_compile_features(glovebake_blender_draco PRIVATE cxx_std_20)
target_compile_options(glovebake_blender_draco PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(glovebake_blender_draco PRIVATE draco::draco)
