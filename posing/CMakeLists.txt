# Registration, example transforms, completion, posing, evaluation. Plain data in and out: no
# file I/O, only core and Eigen.
add_library(glovebake_posing STATIC
  calibrate.cpp
  complete.cpp
  evaluate.cpp
  example_transforms.cpp
  pose.cpp
  register_points.cpp
)
add_library(glovebake::posing ALIAS glovebake_posing)
target_link_libraries(glovebake_posing PUBLIC glovebake::core Eigen3::Eigen)
glovebake_defaults(glovebake_posing)
