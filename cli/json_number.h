#pragma once
// A number in the JSON reports commands write: a value that is not finite (none measured) is null.

#include <cmath>
#include <nlohmann/json.hpp>

namespace glovebake::cli {

inline nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
}

}  // namespace glovebake::cli
