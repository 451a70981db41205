// The per-frame tables of a bake (bake/frame_tables.h): the stream as posed, and the spread at
// every frame of a short take, sampled and interpolated in a long one.

#include "bake/frame_tables.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "samples/sample_hand.h"

namespace glovebake {
namespace {

TEST(FrameTables, TheSpreadIsExactAtItsSampledFramesAndLinearBetween) {
  const SampleHand hand{SampleOptions{}};
  std::vector<PostureExample> examples;
  for (const SampleExample& e : hand.examples()) examples.push_back(e.example);
  const HandModel model = calibrate(hand.rig(), examples, CalibrateOptions{});
  const SpreadModel spread = spread_model(model);
  const GloveTake take = hand.long_take(120.0).glove;  // 14400 frames at 120 Hz
  const std::size_t frames = take.frame_count(), sensors = take.sensors.size();
  ASSERT_GT(frames, kSpreadFrames);
  const std::vector<FrameTable> tables = frame_tables(model, spread, take, 2);
  ASSERT_EQ(tables.size(), 2u);
  EXPECT_EQ(tables[0].key, "glovebake_sensors");
  EXPECT_EQ(tables[0].columns, hand.rig().sensors);
  for (std::size_t f = 0; f < frames; f += 97) {
    for (std::size_t s = 0; s < sensors; ++s)
      EXPECT_EQ(tables[0].values[f * sensors + s], float(take.at(f, s)));
  }
  const FrameTable& table = tables[1];
  EXPECT_EQ(table.key, "glovebake_spread");
  const std::size_t segments = hand.rig().segments.size();
  ASSERT_EQ(table.values.size(), frames * segments);
  const auto direct = [&](std::size_t f) {
    std::vector<double> phi(sensors), out(segments);
    for (std::size_t s = 0; s < sensors; ++s) phi[s] = take.at(f, s);
    completion_spread_mm(spread, model, phi, out);
    return out;
  };
  // The first and the last frame are sampled: exact (to float).
  for (std::size_t f : {std::size_t(0), frames - 1}) {
    const std::vector<double> d = direct(f);
    for (std::size_t n = 0; n < segments; ++n)
      EXPECT_EQ(table.values[f * segments + n], float(d[n]));
  }
  // Linear between the sampled frames: a frame bends the curve only where it is sampled, so
  // at most kSpreadFrames frames are kinks and the rest lie on the line through their
  // neighbours.
  std::size_t kinks = 0, straight = 0;
  for (std::size_t f = 1; f + 1 < frames; ++f) {
    bool kink = false;
    for (std::size_t n = 1; n < segments; ++n) {
      const double a = table.values[(f - 1) * segments + n], b = table.values[f * segments + n],
                   c = table.values[(f + 1) * segments + n];
      kink = kink || std::abs(a - 2.0 * b + c) > 1e-4 * (std::abs(a) + std::abs(c) + 1e-3);
    }
    (kink ? kinks : straight) += 1;
  }
  EXPECT_LE(kinks, kSpreadFrames);
  EXPECT_GT(straight, frames / 2);
  // A short take is computed at every frame.
  GloveTake short_take = take;
  short_take.times_s.resize(300);
  std::vector<double> values;
  for (std::size_t s = 0; s < sensors; ++s)
    for (std::size_t f = 0; f < 300; ++f) values.push_back(take.at(f, s));
  short_take.values = values;
  const FrameTable every = frame_tables(model, spread, short_take, 1)[1];
  for (std::size_t f = 0; f < 300; f += 29) {
    const std::vector<double> d = direct(f);
    for (std::size_t n = 0; n < segments; ++n)
      EXPECT_EQ(every.values[f * segments + n], float(d[n]));
  }
}

}  // namespace
}  // namespace glovebake
