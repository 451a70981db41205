# Deterministic sample hand: rig, meshes, glove + marker sessions, takes, ground truth.
find_package(CGAL REQUIRED)
add_library(glovebake_samples STATIC
  fused_scan.cpp
  glove_model.cpp
  grasps.cpp
  hand_meshes.cpp
  hand_model.cpp
  sample_hand.cpp
  write_sample_hand.cpp
)
add_library(glovebake::samples ALIAS glovebake_samples)
target_link_libraries(glovebake_samples PUBLIC glovebake::importers glovebake::exporter PRIVATE nlohmann_json::nlohmann_json)
# fused_scan.cpp: the segments' signed distances (CGAL's AABB tree), in that file only.
target_link_libraries(glovebake_samples PRIVATE CGAL::CGAL)
glovebake_defaults(glovebake_samples)
