#pragma once
// File names: what readers and writers decide a format by.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace glovebake {

/// The extension with its dot, lower case ("take.PLY" → ".ply"; none → ""): formats are chosen
/// by extension, case-insensitively, everywhere.
inline std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace glovebake
