# Plain data types shared by every stage: rig, markers, glove takes, examples, meshes, errors.
add_library(glovebake_core STATIC
  atomic_file.cpp
  base64.cpp
  camera.cpp
  errors.cpp
  hand.cpp
  grasp_library.cpp
  hand_template.cpp
  input_file.cpp
  load_module.cpp
  marker_spread.cpp
  markers.cpp
  motion.cpp
  take_stream.cpp
)
add_library(glovebake::core ALIAS glovebake_core)
# core/version.h is configured into the build tree (from project(VERSION)).
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
target_include_directories(glovebake_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(glovebake_core PUBLIC Eigen3::Eigen PRIVATE ${CMAKE_DL_LIBS})
glovebake_defaults(glovebake_core)
# Position-independent: the plot module (plot/CMakeLists.txt) links it too.
set_target_properties(glovebake_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
