#pragma once
// glovebake view: one self-contained HTML page that plays every animation of a baked .glb in
// a web browser (three.js inside it; the page is viewer/page/, docs/viewer.md).

#include <cstdint>
#include <filesystem>
#include <string>

#include "importers/read_glb_info.h"

namespace glovebake {

struct ViewerOptions {
  /// A .glb up to this size goes inside the page (base64, a third larger); a larger one is
  /// read from beside the page, so a one-hour take (~200 MB) does not make a 270 MB page.
  std::uintmax_t inline_limit_bytes = 50'000'000;  // 50 MB
  bool inline_glb = true;  // false: read it from beside the page whatever its size
};

/// What was written.
struct ViewerPage {
  GlbInfo glb;                // the file's takes, as read from its JSON
  bool inlined = false;       // the .glb is inside the page
  std::string glb_reference;  // the .glb from the page's folder ('/'-separated), when not
  std::uintmax_t page_bytes = 0;
};

/// Writes the page `html` for `glb` (atomically). The page names the .glb by its path relative
/// to the page's folder, so both must stay where they are when the .glb is not inlined.
/// Throws OutputError before any work when `html` cannot be written (check_output), InputError
/// (file, place, what) when `glb` is missing or not a .glb. Draco meshes (bake --draco) are
/// decoded by the page (three's decoder, inlined).
ViewerPage write_viewer(const std::filesystem::path& glb, const std::filesystem::path& html,
                        const ViewerOptions& options = {});

/// The same page for a live preview (viewer/live_server.h): it loads hand.glb from the server
/// it came from and poses it with the frames of its event stream; `name` is its title.
std::string live_viewer_page(const std::string& name, std::uintmax_t glb_bytes);

}  // namespace glovebake
