# Accuracy of the completion, as data: error statistics, held-out and leave-one-out evaluation
# against measured postures, the sample's dense ground-truth error, the point-joint baseline,
# the completion curves, and the Table 1 and fidelity reports (docs/table1.md, docs/fidelity.md).
# No files: the programs in tools/ and cli/ read, write and print.
add_library(glovebake_evaluation STATIC
  completion_curves.cpp
  dense_error.cpp
  error_summary.cpp
  evaluate.cpp
  fidelity.cpp
  hand_family.cpp
  plan_examples.cpp
  point_joint_model.cpp
  table1.cpp
)
add_library(glovebake::evaluation ALIAS glovebake_evaluation)
target_link_libraries(glovebake_evaluation PUBLIC glovebake::posing glovebake::samples)
glovebake_defaults(glovebake_evaluation)
