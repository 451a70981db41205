# The glovebake program: a thin shell that parses arguments and calls the libraries.
add_executable(glovebake
  args.cpp
  calibrate.cpp
  common.cpp
  convert.cpp
  demo.cpp
  evaluate.cpp
  inspect.cpp
  main.cpp
  predict.cpp
  sample.cpp
)
target_link_libraries(glovebake PRIVATE glovebake::importers glovebake::posing glovebake::samples nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake)
