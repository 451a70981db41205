# The glovebake program: a thin shell that parses arguments and calls the libraries.
add_executable(glovebake
  args.cpp
  convert.cpp
  inspect.cpp
  main.cpp
)
target_link_libraries(glovebake PRIVATE glovebake::importers nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake)
