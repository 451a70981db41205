#include "evaluation/error_summary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace glovebake {

ErrorSummary summarise(std::span<const double> errors_mm) {
  ErrorSummary out;
  out.count = errors_mm.size();
  if (errors_mm.empty()) {
    out.mean_mm = out.median_mm = out.p95_mm = out.max_mm =
        std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // Summed in the caller's order, as evaluate() always did. The reports summed the sorted
  // errors; that moves their means by rounding only (docs/table1.md and docs/fidelity.md
  // regenerate byte-identical).
  double sum = 0.0;
  for (double e : errors_mm) sum += e;
  const std::size_t n = errors_mm.size();
  out.mean_mm = sum / double(n);
  std::vector<double> sorted(errors_mm.begin(), errors_mm.end());
  std::sort(sorted.begin(), sorted.end());
  out.median_mm = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  const auto rank = static_cast<std::size_t>(std::ceil(0.95 * double(n)));  // 1-based
  out.p95_mm = sorted[std::max<std::size_t>(rank, 1) - 1];
  out.max_mm = sorted.back();
  return out;
}

}  // namespace glovebake
