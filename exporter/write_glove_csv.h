#pragma once

#include <filesystem>

#include "core/glove_take.h"

namespace glovebake {

/// CSV `time,<sensor>,...` that read_glove_csv reads back exactly (shortest round-trip
/// decimal form); dropouts as empty cells. Written atomically. Throws OutputError.
void write_glove_csv(const std::filesystem::path& path, const GloveTake& take);

}  // namespace glovebake
