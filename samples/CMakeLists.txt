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

# Table 1 reproduction: the paper's sec. 5.2 experiment on the sample hand (docs/table1.md).
target_sources(glovebake_samples PRIVATE table1.cpp)
target_link_libraries(glovebake_samples PUBLIC glovebake::posing)
add_executable(glovebake-table1 reproduce_table1.cpp)
target_link_libraries(glovebake-table1 PRIVATE glovebake::samples glovebake::posing)
glovebake_defaults(glovebake-table1)

# fidelity report: dense ground-truth error of every completion method over several seeds,
# negative-example detection, point-joint baseline (docs/fidelity.md).
add_executable(glovebake-fidelity fidelity_report.cpp)
target_link_libraries(glovebake-fidelity PRIVATE glovebake::samples glovebake::posing)
glovebake_defaults(glovebake-fidelity)
