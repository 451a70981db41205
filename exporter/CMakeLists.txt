# Writers of every output format: glTF 2.0 (plain or KHR_draco_mesh_compression), markers (TRC,
# CSV), meshes (PLY/OBJ/STL/OFF through OpenMesh), glove CSV, the model file, plots. tinygltf is
# compiled once, in importers/ (glovebake_tinygltf); the glTF writer validates its model with
# importers/validate_gltf.cpp, the pass that also checks files read back.
find_package(draco REQUIRED)
find_package(OpenMesh REQUIRED)
# Images (write_plot.cpp): OpenImageIO, GLOBAL so the tests can read the PNGs back. Debian's
# OpenImageIOTargets.cmake lists /usr/include/opencv4 (OIIO was built with OpenCV) although no
# OIIO header needs it; CMake rejects a missing include directory of an imported target, so it is
# filtered out here rather than installing OpenCV's headers.
find_package(OpenImageIO CONFIG REQUIRED GLOBAL)
foreach(property INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${property})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${property} "${dirs}")
  endif()
endforeach()

add_library(glovebake_exporter STATIC
  encode_draco_primitive.cpp
  estimate_pivots.cpp
  node_keys.cpp
  plot_module.cpp
  # glTF: write_gltf.cpp orchestrates one writer per object kind (gltf_*.cpp)
  gltf_animation.cpp
  gltf_buffer.cpp
  gltf_container.cpp
  gltf_meshes.cpp
  gltf_nodes.cpp
  write_gltf.cpp
  write_glove_csv.cpp
  write_markers.cpp
  write_mesh.cpp
  write_model.cpp
)
add_library(glovebake::exporter ALIAS glovebake_exporter)
target_link_libraries(glovebake_exporter
  PUBLIC glovebake::core glovebake::posing
  PRIVATE glovebake::importers glovebake_tinygltf draco::draco nlohmann_json::nlohmann_json OpenMeshCore ${CMAKE_DL_LIBS})
glovebake_defaults(glovebake_exporter)

# Plots (write_plot.cpp) are drawn in a module of their own, loaded by plot_module.cpp when a
# command draws: linking OpenImageIO into the program would make every command start about a
# second later (Debian's OIIO pulls in OpenCV, GDAL, ffmpeg, ...: 260 shared libraries).
add_library(glovebake_plot MODULE write_plot.cpp ${PROJECT_SOURCE_DIR}/core/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/core/errors.cpp)
target_include_directories(glovebake_plot PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(glovebake_plot PRIVATE OpenImageIO::OpenImageIO Eigen3::Eigen)
set_target_properties(glovebake_plot PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_link_options(glovebake_plot PRIVATE -Wl,-Bsymbolic)
glovebake_defaults(glovebake_plot)
target_compile_definitions(glovebake_exporter PRIVATE
  GLOVEBAKE_BUILD_PLOT_MODULE="$<TARGET_FILE:glovebake_plot>")
add_dependencies(glovebake_exporter glovebake_plot)
install(TARGETS glovebake_plot LIBRARY DESTINATION lib/glovebake)  # where plot_module.cpp looks

# Blender's glTF importer decodes Draco through libextern_draco.so, which Debian does not ship.
add_subdirectory(blender_draco)
