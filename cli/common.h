#pragma once
// Pieces several commands share: the --method option.

#include <optional>
#include <string>

#include "cli/args.h"
#include "posing/calibrate.h"

namespace glovebake::cli {

/// --method value, or `fallback` when absent; UsageError for an unknown name.
CompletionMethod parse_method_option(const std::optional<std::string>& text,
                                     CompletionMethod fallback);

}  // namespace glovebake::cli
