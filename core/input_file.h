#pragma once
// The one check every reader runs before it opens an input file. On Linux a directory opens as
// a stream, and reading it then fails in ways that name neither the file nor the reason
// (libstdc++'s filebuf throws std::ios_base::failure on EISDIR; seeking to a directory's end
// gives a size of 2^63 - 1, so a reader that reserves it throws std::bad_alloc).

#include <filesystem>

namespace glovebake {

/// Throws InputError(path, "", what) unless `path` is a regular file (or a link to one):
/// "is a directory", "no such file", or "not a regular file" (a device, a pipe, a socket).
void check_input_file(const std::filesystem::path& path);

}  // namespace glovebake
