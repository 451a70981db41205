#include "bake/frame_tables.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <thread>

namespace glovebake {

std::vector<FrameTable> frame_tables(const HandModel& model, const SpreadModel& spread,
                                     const GloveTake& uniform, unsigned threads) {
  const HandRig& rig = model.rig;
  assert(uniform.sensors.size() == rig.sensors.size() && threads >= 1);
  const std::size_t frames = uniform.frame_count();
  const std::size_t sensors = rig.sensors.size(), segments = rig.segments.size();

  FrameTable glove{"glovebake_sensors", "counts", rig.sensors, {}};
  glove.values.resize(frames * sensors);
  for (std::size_t s = 0; s < sensors; ++s) {
    const std::span<const double> channel = uniform.channel(s);
    for (std::size_t f = 0; f < frames; ++f) glove.values[f * sensors + s] = float(channel[f]);
  }

  FrameTable spread_table{"glovebake_spread", "mm", {}, {}};
  for (const Segment& s : rig.segments) spread_table.columns.push_back(s.name);
  spread_table.values.resize(frames * segments);
  // The frames it is computed at: all, or kSpreadFrames evenly spaced (first and last included).
  const std::size_t computed = std::min(frames, kSpreadFrames);
  const auto frame_of = [&](std::size_t i) {
    return computed < 2 ? i : (i * (frames - 1) + (computed - 1) / 2) / (computed - 1);
  };
  std::vector<double> at(computed * segments);
  const auto work = [&](std::size_t begin, std::size_t end) {
    std::vector<double> phi(sensors);
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t f = frame_of(i);
      for (std::size_t s = 0; s < sensors; ++s) phi[s] = uniform.at(f, s);
      completion_spread_mm(spread, model, phi,
                           std::span<double>(at.data() + i * segments, segments));
    }
  };
  const std::size_t runs = std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(computed, 1));
  std::vector<std::thread> workers;
  for (std::size_t r = 1; r < runs; ++r)
    workers.emplace_back(work, r * computed / runs, (r + 1) * computed / runs);
  work(0, computed / runs);
  for (std::thread& w : workers) w.join();
  if (computed == frames) {
    std::copy(at.begin(), at.end(), spread_table.values.begin());
  } else {  // frames > kSpreadFrames ≥ 2: each frame between the two computed ones around it
    std::size_t i = 0;
    for (std::size_t f = 0; f < frames; ++f) {
      while (i + 2 < computed && frame_of(i + 1) <= f) ++i;
      const std::size_t f0 = frame_of(i), f1 = frame_of(i + 1);
      const double t = double(f - f0) / double(f1 - f0);
      for (std::size_t n = 0; n < segments; ++n) {
        const double a = at[i * segments + n], b = at[(i + 1) * segments + n];
        spread_table.values[f * segments + n] = float(a + t * (b - a));
      }
    }
  }
  return {std::move(glove), std::move(spread_table)};
}

std::string spread_note(const std::string& take, const FrameTable& spread) {
  const std::size_t columns = spread.columns.size();
  const std::size_t frames = columns ? spread.values.size() / columns : 0;
  if (frames == 0) return take + ": no frames";
  std::vector<float> largest(frames, 0.0f);
  std::size_t worst_frame = 0, worst_column = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t c = 0; c < columns; ++c) {
      const float v = spread.values[f * columns + c];
      if (v > largest[f]) largest[f] = v;
      if (v > spread.values[worst_frame * columns + worst_column])
        worst_frame = f, worst_column = c;
    }
  }
  std::vector<float> sorted = largest;
  std::sort(sorted.begin(), sorted.end());
  const auto rank = [&](double q) {  // nearest rank
    return sorted[std::min(frames - 1, std::size_t(std::ceil(q * double(frames))) - 1)];
  };
  char text[256];
  std::snprintf(text, sizeof text,
                ": completion spread (how far the pose moves with the examples used, "
                "docs/method.md) median %.1f mm, 95 %% %.1f mm, largest %.1f mm (%s, frame %zu)",
                double(rank(0.5)), double(rank(0.95)),
                double(spread.values[worst_frame * columns + worst_column]),
                spread.columns[worst_column].c_str(), worst_frame);
  return take + text;
}

}  // namespace glovebake
