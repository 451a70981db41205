#include "animation/repair.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.h"

namespace glovebake {
namespace {

double median_of_3(double a, double b, double c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

// Appends runs of frames where `hit(f)` holds as issues of `kind`.
template <typename Hit>
void add_runs(const GloveTake& take, StreamIssueKind kind, std::size_t min_count, Hit hit,
              std::vector<StreamIssue>& issues) {
  const std::size_t n = take.frame_count();
  for (std::size_t f = 0; f < n;) {
    if (!hit(f)) {
      ++f;
      continue;
    }
    std::size_t end = f + 1;
    while (end < n && hit(end)) ++end;
    if (end - f >= min_count)
      issues.push_back({kind, take.times_s[f], take.times_s[end - 1], f, end - f});
    f = end;
  }
}

void check_times(const GloveTake& take) {
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    const double t = take.times_s[f];
    if (!std::isfinite(t))
      throw InputError(take.name, "frame " + std::to_string(f), "time stamp is not finite");
    if (f > 0 && t < take.times_s[f - 1]) {
      throw InputError(take.name, "frame " + std::to_string(f),
                       "time goes back from " + std::to_string(take.times_s[f - 1]) + " s to " +
                           std::to_string(t) + " s (time stamps must not decrease)");
    }
  }
}

// Spikes: detected on the raw column, written to `column`.
void remove_spikes(const GloveTake& take, std::span<double> column, const RepairOptions& options,
                   std::vector<StreamIssue>& issues) {
  const std::size_t n = column.size();
  if (options.spike_threshold <= 0 || n < 3) return;
  const std::vector<double> raw(column.begin(), column.end());
  const auto window = static_cast<std::size_t>(std::max(options.spike_window, 1));
  std::vector<double> diffs;
  std::vector<char> spike(n, 0);
  for (std::size_t f = 1; f + 1 < n; ++f) {
    const double a = raw[f - 1], x = raw[f], b = raw[f + 1];
    if (!std::isfinite(a) || !std::isfinite(x) || !std::isfinite(b)) continue;
    const double m = median_of_3(a, x, b);
    const double deviation = std::abs(x - m);
    if (deviation <= options.spike_min_counts) continue;  // cheap exit for the common case
    diffs.clear();
    const std::size_t lo = f > window ? f - window : 0;
    const std::size_t hi = std::min(n - 1, f + window);
    for (std::size_t j = lo; j < hi; ++j) {
      const double d = raw[j + 1] - raw[j];
      if (std::isfinite(d)) diffs.push_back(std::abs(d));
    }
    std::nth_element(diffs.begin(), diffs.begin() + diffs.size() / 2, diffs.end());
    const double variation = diffs[diffs.size() / 2];  // >= 2 finite diffs: those around f
    if (deviation > options.spike_threshold * variation) {
      column[f] = m;
      spike[f] = 1;
    }
  }
  add_runs(
      take, StreamIssueKind::spike, 1, [&](std::size_t f) { return spike[f] != 0; }, issues);
}

void fill_dropouts(const GloveTake& take, std::span<double> column, const RepairOptions& options,
                   std::vector<StreamIssue>& issues) {
  const std::size_t n = column.size();
  for (std::size_t f = 0; f < n;) {
    if (!std::isnan(column[f])) {
      ++f;
      continue;
    }
    std::size_t end = f + 1;
    while (end < n && std::isnan(column[end])) ++end;
    const StreamIssue run{StreamIssueKind::dropout, take.times_s[f], take.times_s[end - 1], f,
                          end - f};
    // max_gap_s > 0 first: a hole between repeated time stamps is 0 s long, and 0 fills nothing.
    if (options.max_gap_s > 0 && f > 0 && end < n &&
        take.times_s[end] - take.times_s[f - 1] <= options.max_gap_s) {
      const double ta = take.times_s[f - 1], tb = take.times_s[end];
      const double a = column[f - 1], b = column[end];
      for (std::size_t g = f; g < end; ++g) {
        // Repeated time stamps around the hole: fall back to the sample index.
        const double u =
            tb > ta ? (take.times_s[g] - ta) / (tb - ta) : double(g - f + 1) / double(end - f + 1);
        column[g] = a + (b - a) * u;
      }
      issues.push_back(run);
      issues.back().kind = StreamIssueKind::dropout_filled;
    } else {
      issues.push_back(run);
    }
    f = end;
  }
}

void find_stuck(const GloveTake& take, std::span<const double> column, const RepairOptions& options,
                std::vector<StreamIssue>& issues) {
  if (options.stuck_s <= 0) return;
  const std::size_t n = column.size();
  for (std::size_t f = 0; f < n;) {
    std::size_t end = f + 1;
    if (std::isfinite(column[f])) {
      while (end < n && column[end] == column[f]) ++end;
      if (take.times_s[end - 1] - take.times_s[f] > options.stuck_s) {
        issues.push_back(
            {StreamIssueKind::stuck, take.times_s[f], take.times_s[end - 1], f, end - f});
      }
    }
    f = end;
  }
}

}  // namespace

const char* issue_name(StreamIssueKind kind) {
  switch (kind) {
    case StreamIssueKind::dropout_filled:
      return "dropout (filled)";
    case StreamIssueKind::dropout:
      return "dropout";
    case StreamIssueKind::spike:
      return "spike";
    case StreamIssueKind::stuck:
      return "stuck";
    case StreamIssueKind::saturated_low:
      return "saturated (min)";
    case StreamIssueKind::saturated_high:
      return "saturated (max)";
  }
  return "?";
}

std::size_t StreamReport::count(StreamIssueKind kind) const {
  std::size_t total = 0;
  for (const SensorReport& s : sensors) {
    total += std::size_t(std::count_if(s.issues.begin(), s.issues.end(),
                                       [&](const StreamIssue& i) { return i.kind == kind; }));
  }
  return total;
}

std::size_t StreamReport::samples(StreamIssueKind kind) const {
  std::size_t total = 0;
  for (const SensorReport& s : sensors) {
    for (const StreamIssue& i : s.issues) total += i.kind == kind ? i.count : 0;
  }
  return total;
}

StreamReport repair(GloveTake& take, const RepairOptions& options) {
  check_times(take);
  StreamReport report;
  report.take = take.name;
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    SensorReport sensor{take.sensors[s], {}};
    std::span<double> column = take.channel(s);
    remove_spikes(take, column, options, sensor.issues);
    fill_dropouts(take, column, options, sensor.issues);
    find_stuck(take, column, options, sensor.issues);
    if (!std::isnan(options.adc_min)) {
      add_runs(
          take, StreamIssueKind::saturated_low, 1,
          [&](std::size_t f) { return column[f] <= options.adc_min; }, sensor.issues);
    }
    if (!std::isnan(options.adc_max)) {
      add_runs(
          take, StreamIssueKind::saturated_high, 1,
          [&](std::size_t f) { return column[f] >= options.adc_max; }, sensor.issues);
    }
    std::stable_sort(sensor.issues.begin(), sensor.issues.end(),
                     [](const StreamIssue& a, const StreamIssue& b) {
                       return a.kind != b.kind ? a.kind < b.kind : a.first_frame < b.first_frame;
                     });
    report.sensors.push_back(std::move(sensor));
  }
  return report;
}

}  // namespace glovebake
