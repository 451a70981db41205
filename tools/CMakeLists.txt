# The programs that regenerate the accuracy documents, thin mains over glovebake::evaluation:
#   glovebake-table1    the paper's sec. 5.2 experiment on the sample hand (docs/table1.md)
#   glovebake-fidelity  dense ground-truth error of every completion method over several sample
#                       settings, negative-example detection, point-joint baseline
#                       (docs/fidelity.md)
add_executable(glovebake-table1 reproduce_table1.cpp)
target_link_libraries(glovebake-table1 PRIVATE glovebake::evaluation)
glovebake_defaults(glovebake-table1)

add_executable(glovebake-fidelity fidelity_report.cpp)
target_link_libraries(glovebake-fidelity PRIVATE glovebake::evaluation)
glovebake_defaults(glovebake-fidelity)
