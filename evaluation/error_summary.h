#pragma once
// Statistics of a set of marker errors |posed − true| (mm): the figures every accuracy report
// of glovebake gives (evaluate, docs/table1.md, docs/fidelity.md).

#include <cstddef>
#include <span>

namespace glovebake {

/// mean, median, p95 and max of `count` errors (mm). median: the middle value of the sorted
/// errors, the mean of the two middle ones for an even count; p95: nearest rank, the value at
/// rank ⌈0.95 N⌉ (1-based) of the sorted errors; max: the largest. All NaN for no errors.
struct ErrorSummary {
  std::size_t count = 0;  // errors summarised (markers compared)
  double mean_mm = 0.0;
  double median_mm = 0.0;
  double p95_mm = 0.0;
  double max_mm = 0.0;
};

/// Summarises `errors_mm` (finite, ≥ 0, any order). The mean is summed in the given order.
ErrorSummary summarise(std::span<const double> errors_mm);

}  // namespace glovebake
