#include "cli/common.h"

namespace glovebake::cli {

CompletionMethod parse_method_option(const std::optional<std::string>& text,
                                     CompletionMethod fallback) {
  if (!text) return fallback;
  auto method = parse_completion_method(*text);
  if (!method)
    throw UsageError("unknown --method '" + *text +
                     "' (auto, coupled, kinematic, linear, idw1, idw2)");
  return *method;
}

}  // namespace glovebake::cli
