# Deterministic sample hand: rig, meshes, glove + marker sessions, takes, ground truth.
add_library(glovebake_samples STATIC
  glove_model.cpp
  grasps.cpp
  hand_meshes.cpp
  hand_model.cpp
  sample_hand.cpp
  write_sample_hand.cpp
)
add_library(glovebake::samples ALIAS glovebake_samples)
target_link_libraries(glovebake_samples PUBLIC glovebake::importers glovebake::exporter PRIVATE nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake_samples)
