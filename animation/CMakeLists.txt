# Between posing and export: glove streams made uniform and clean, keys made compact.
add_library(glovebake_animation STATIC
  process_take.cpp
  resample.cpp
  sample_root.cpp
  sync_root.cpp
  take_rate.cpp
  # stream repair, smoothing, trim / re-zero, keyframe reduction
  reduce_keys.cpp
  repair.cpp
  rezero.cpp
  smooth.cpp
  trim.cpp
)
add_library(glovebake::animation ALIAS glovebake_animation)
target_link_libraries(glovebake_animation PUBLIC glovebake::core glovebake::posing)
glovebake_defaults(glovebake_animation)
