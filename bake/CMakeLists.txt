# The bake pipeline as a library: request in, result out, progress as a callback. It joins the
# layers below (importers → posing → animation → exporter); cli/ only parses and prints.
add_library(glovebake_bake STATIC
  bake_takes.cpp
  batch.cpp
  build_rig.cpp
  collect_examples.cpp
  farm.cpp
  frame_tables.cpp
  live_preview.cpp
  place_root.cpp
  pose_hand.cpp
  predict_markers.cpp
  prepare_take.cpp
  range_check.cpp
  render_take.cpp
  take_sheet.cpp
  steady_window.cpp
)
add_library(glovebake::bake ALIAS glovebake_bake)
target_link_libraries(glovebake_bake
  PUBLIC glovebake::core glovebake::posing glovebake::animation glovebake::exporter
         glovebake::importers  # read_glove_csv.h's options in prepare_take.h
         glovebake::render     # render_take.h, take_sheet.h
         glovebake::plot       # take_sheet.cpp: the plots' font
         glovebake::capture    # live_preview.h: the glove profile, records decoded as captured
         glovebake::viewer     # live_preview.h: the preview server
  PRIVATE nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake_bake)
