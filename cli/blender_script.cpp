// glovebake blender-script: the Blender import script, printed or written.

#include "exporter/blender_script.h"

#include <iostream>

#include "cli/commands.h"

namespace glovebake::cli {
namespace {

int run_blender_script(Args& args) {
  const auto out = args.option("--output", "-o");
  const auto rest = args.positionals();
  args.finish();
  if (!rest.empty()) throw UsageError("unexpected argument '" + rest[0] + "'");
  if (!out) {
    std::cout << blender_import_script();
    return 0;
  }
  write_blender_import_script(*out);
  std::cout << "wrote " << *out << "; run: blender --python " << *out
            << " -- TAKE.glb [--take NAME] [--clear] [--save FILE.blend]\n";
  return 0;
}

}  // namespace

const Command kBlenderScriptCommand = {
    "blender-script", "the Blender import script: the take's frame rate and range, Debian fixes",
    "usage: glovebake blender-script [-o FILE.py]\n\n"
    "Prints (or writes) the Python script that imports a baked .glb/.gltf into Blender the way\n"
    "it was baked: the scene's frame rate set to the take's key rate before the import (Blender's\n"
    "importer puts a key at t seconds on frame t x scene fps and never sets the rate), the frame\n"
    "range set to the take, the chosen take made the active action, the studio camera (bake's\n"
    "camera option) made the scene camera with its image size and principal point, and the\n"
    "importer's Smooth shading (Debian 12's Blender 3.4.1 fails with its default). The script's\n"
    "first lines say how to run it and what it takes (which take, an empty scene first, saving\n"
    "a .blend); writing it prints the command line. A Draco file needs Blender started with\n"
    "BLENDER_EXTERN_DRACO_LIBRARY_PATH set to the decoder glovebake builds (docs/blender.md).\n\n"
    "options:\n"
    "  -o, --output FILE.py  write the script there instead of printing it\n\n"
    "example: glovebake blender-script -o glovebake_import.py\n",
    run_blender_script};

}  // namespace glovebake::cli
