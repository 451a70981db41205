# The glovebake program: a thin shell that parses arguments and calls the libraries.
add_executable(glovebake
  args.cpp
  bake.cpp
  bake_options.cpp
  batch.cpp
  batch_farm.cpp
  blender_script.cpp
  calibrate.cpp
  capture.cpp
  common.cpp
  convert.cpp
  demo.cpp
  devices.cpp
  evaluate.cpp
  examples.cpp
  inspect.cpp
  pose.cpp
  main.cpp
  plan.cpp
  predict.cpp
  render.cpp
  sheet.cpp
  rig.cpp
  sample.cpp
  segment.cpp
  view.cpp
)
target_link_libraries(glovebake PRIVATE glovebake::bake glovebake::importers glovebake::posing glovebake::animation glovebake::exporter glovebake::samples nlohmann_json::nlohmann_json)
target_link_libraries(glovebake PRIVATE glovebake::evaluation glovebake::plot)  # evaluate, demo
target_link_libraries(glovebake PRIVATE glovebake::viewer)  # view
target_link_libraries(glovebake PRIVATE glovebake::render)  # render
target_link_libraries(glovebake PRIVATE glovebake::scan)  # segment
# demo prints a Blender command line with the Draco decoder the build makes (`make demo` builds
# it), when it is still there.
target_compile_definitions(glovebake PRIVATE
  GLOVEBAKE_BLENDER_DRACO="$<TARGET_FILE:glovebake_blender_draco>")
glovebake_defaults(glovebake)
install(TARGETS glovebake RUNTIME DESTINATION bin)
# capture: device profiles ship in profiles/; `--profile NAME` looks in the installed folder
# (beside the program's prefix, then the configured one) and in the source tree.
include(GNUInstallDirs)
target_link_libraries(glovebake PRIVATE glovebake::capture)
target_compile_definitions(glovebake PRIVATE
  GLOVEBAKE_INSTALLED_PROFILES_DIR="${CMAKE_INSTALL_FULL_DATADIR}/glovebake/profiles"
  GLOVEBAKE_SOURCE_PROFILES_DIR="${PROJECT_SOURCE_DIR}/profiles")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/profiles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/glovebake/profiles)
