#include "viewer/write_viewer.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/atomic_file.h"
#include "core/base64.h"
#include "core/errors.h"

namespace glovebake {
namespace {

// kPageHead, kPageMiddle, kPageTail (the page around its config and its data) and
// kThreeVersion: viewer/page/ with three.js put in by viewer/page/assemble.mjs at build time.
#include "viewer_page.inc"

template <std::size_t N>
void write_pieces(std::ostream& out, const std::string_view (&pieces)[N]) {
  for (std::string_view piece : pieces) out << piece;
}

/// The page's config (#glovebake-config): JSON that cannot end its <script> element early.
std::string config_text(const nlohmann::json& config) {
  std::string text = config.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  for (std::size_t at = 0; (at = text.find("</", at)) != std::string::npos; at += 3) {
    text.replace(at, 2, "<\\/");  // a JSON escape of '/'
  }
  return text;
}

std::string config_json(const std::filesystem::path& glb, const ViewerPage& page) {
  nlohmann::json config;
  config["name"] = glb.filename().string();
  config["file"] = page.glb_reference;
  config["bytes"] = page.glb.bytes;
  config["inline"] = page.inlined;
  return config_text(config);
}

/// The .glb as base64 (no line breaks), read and encoded a block at a time.
void write_base64(std::ostream& out, const std::filesystem::path& glb, std::uintmax_t bytes) {
  std::ifstream in(glb, std::ios::binary);
  if (!in) throw InputError(glb.string(), "", "cannot open");
  std::vector<std::uint8_t> block(3 << 20);  // a multiple of 3: no padding between blocks
  std::uintmax_t done = 0;
  while (done < bytes) {
    const auto want =
        static_cast<std::size_t>(std::min<std::uintmax_t>(block.size(), bytes - done));
    in.read(reinterpret_cast<char*>(block.data()), static_cast<std::streamsize>(want));
    if (static_cast<std::size_t>(in.gcount()) != want) {
      throw InputError(glb.string(), "byte " + std::to_string(done + in.gcount()),
                       "cannot read (did the file change while it was read?)");
    }
    out << base64_encode(std::span(block.data(), want));
    done += want;
  }
}

}  // namespace

ViewerPage write_viewer(const std::filesystem::path& glb, const std::filesystem::path& html,
                        const ViewerOptions& options) {
  check_output(html, std::span(&glb, 1));
  ViewerPage page;
  page.glb = read_glb_info(glb);
  page.inlined = options.inline_glb && page.glb.bytes <= options.inline_limit_bytes;
  if (!page.inlined) {
    namespace fs = std::filesystem;
    const fs::path folder = fs::absolute(html).lexically_normal().parent_path();
    const fs::path relative = fs::absolute(glb).lexically_normal().lexically_relative(folder);
    page.glb_reference = (relative.empty() ? fs::absolute(glb) : relative).generic_string();
  } else {
    page.glb_reference = glb.filename().generic_string();
  }

  AtomicFile file(html, /*binary=*/true);
  std::ostream& out = file.stream();
  write_pieces(out, kPageHead);
  out << config_json(glb, page);
  write_pieces(out, kPageMiddle);
  if (page.inlined) write_base64(out, glb, page.glb.bytes);
  write_pieces(out, kPageTail);
  file.commit();
  page.page_bytes = std::filesystem::file_size(html);
  return page;
}

std::string live_viewer_page(const std::string& name, std::uintmax_t glb_bytes) {
  nlohmann::json config;
  config["name"] = name;
  config["file"] = "hand.glb";
  config["bytes"] = glb_bytes;
  config["inline"] = false;
  config["live"] = "stream";  // the event stream, beside the page
  std::ostringstream out;
  write_pieces(out, kPageHead);
  out << config_text(config);
  write_pieces(out, kPageMiddle);
  write_pieces(out, kPageTail);
  return out.str();
}

}  // namespace glovebake
