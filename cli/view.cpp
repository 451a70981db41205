// glovebake view: a baked .glb as one HTML page that plays it in a web browser.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "cli/commands.h"
#include "cli/common.h"
#include "viewer/write_viewer.h"

namespace glovebake::cli {
namespace {

std::string megabytes(std::uintmax_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return text;
}

int run_view(Args& args) {
  const auto out = args.option("--output", "-o");
  const bool no_inline = args.flag("--no-inline");
  const auto inputs = args.positionals();
  args.finish();
  if (inputs.size() != 1) throw UsageError("expected one TAKE.glb");
  if (!out) throw UsageError("missing -o PAGE.html");
  require_extension(*out, {".html", ".htm"});

  ViewerOptions options;
  options.inline_glb = !no_inline;
  const ViewerPage page = write_viewer(inputs[0], *out, options);

  std::cout << "wrote " << *out << " (" << megabytes(page.page_bytes)
            << "): " << page.glb.takes.size() << (page.glb.takes.size() == 1 ? " take" : " takes");
  for (std::size_t i = 0; i < page.glb.takes.size(); ++i) {
    const GlbTake& take = page.glb.takes[i];
    std::cout << (i == 0 ? " (" : ", ") << (take.name.empty() ? "unnamed" : take.name);
    if (take.frames > 0) std::cout << ": " << take.frames << " frames";
    if (take.fps > 0) std::cout << " at " << take.fps << " Hz";
    if (i + 1 == page.glb.takes.size()) std::cout << ")";
  }
  std::cout << "\n";
  if (page.inlined) {
    std::cout << "the .glb is inside the page: open it in a web browser\n";
  } else {
    std::cout << "the page reads " << page.glb_reference << " (" << megabytes(page.glb.bytes)
              << (no_inline ? "" : ", over the 50 MB inline limit")
              << ") from beside it: keep both together\n"
                 "opened from disk the page asks for the file (pick or drop it); served over "
                 "http it loads it itself (docs/viewer.md)\n";
  }
  return 0;
}

}  // namespace

const Command kViewCommand = {
    "view", "a baked .glb as one HTML page that plays it in a web browser",
    "usage: glovebake view TAKE.glb -o PAGE.html [--no-inline]\n\n"
    "Writes one self-contained HTML page that plays every animation of the file in a web\n"
    "browser (three.js is inside the page; nothing is fetched from the network): play and\n"
    "pause, a time slider with frame numbers, speed, a take picker, an orbit camera, the\n"
    "file's camera when it has one (`glovebake bake --camera`), and segment names under the\n"
    "pointer.\n"
    "Every key is played as baked: poses are never decimated. The frame numbers come from\n"
    "each animation's extras ({\"fps\", \"frames\"}, as bake writes them).\n"
    "A .glb up to 50 MB goes inside the page (base64); a larger one, such as a one-hour take,\n"
    "is read from beside the page instead: opened from disk the page asks for it (pick or\n"
    "drop the file), served over http it loads it itself. Draco-compressed files\n"
    "(`glovebake bake --draco`) are not read yet. docs/viewer.md has the details.\n\n"
    "options:\n"
    "  -o, --output PAGE.html  the page to write (.html or .htm; its folder must exist)\n"
    "  --no-inline             read the .glb from beside the page whatever its size\n\n"
    "example: glovebake view hand.glb -o hand.html\n",
    run_view};

}  // namespace glovebake::cli
