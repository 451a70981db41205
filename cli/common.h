#pragma once
// Pieces several commands share: option parsing for methods, reading a take for a model.

#include <optional>
#include <string>

#include "cli/args.h"
#include "core/glove_take.h"
#include "posing/calibrate.h"

namespace glovebake::cli {

/// --method value, or `fallback` when absent; UsageError for an unknown name.
CompletionMethod parse_method_option(const std::optional<std::string>& text,
                                     CompletionMethod fallback);

/// The take's columns in the model's sensor order, named after its file for error messages.
GloveTake read_take_for(const HandModel& model, const std::string& path, unsigned threads = 1);

/// Frames (over all driving sensors) whose value lies outside the examples' range.
std::size_t count_out_of_range(const HandModel& model, const GloveTake& take);

}  // namespace glovebake::cli
