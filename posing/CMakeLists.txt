# Registration, example transforms, completion, posing, evaluation. Plain data in and out: no
# file I/O, only core and Eigen.
add_library(glovebake_posing STATIC
  calibrate.cpp
  complete.cpp
  evaluate.cpp
  example_transforms.cpp
  pose.cpp
  register_points.cpp
  # beyond the paper: kinematic / coupled / automatic completion, negative-example detection
  detect_negatives.cpp
  fit_coupled.cpp
  fit_kinematic.cpp
  select_completion.cpp
)
add_library(glovebake::posing ALIAS glovebake_posing)
target_link_libraries(glovebake_posing PUBLIC glovebake::core Eigen3::Eigen)
glovebake_defaults(glovebake_posing)
# The per-frame loops of pose_take run over blocks of frames and are meant to vectorise:
# sqrt without errno (never read) and GCC's -O3 cost model instead of -O2's "very cheap" one.
target_compile_options(glovebake_posing PRIVATE -fno-math-errno
                       $<$<CXX_COMPILER_ID:GNU>:-fvect-cost-model=dynamic>)
