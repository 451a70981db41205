#include "samples/glove_model.h"

#include <algorithm>
#include <cmath>

#include "samples/sample_random.h"

namespace glovebake::sample_glove {
namespace {

// Working range of each sensor's angle, degrees (glove order), used to fit the curve into 8 bits.
constexpr std::array<std::array<double, 2>, kSensorCount> kRange = {{
    {-10, 80},
    {-15, 70},
    {-20, 90},  // thumb roll, mcp, ip
    {-25, 100},
    {-5, 115},
    {-25, 100},
    {-5, 115},  // index, middle mcp/pip
    {-25, 100},
    {-5, 115},
    {-25, 100},
    {-5, 115},  // ring, little mcp/pip
    {-25, 50},
    {-15, 35},
    {-15, 35},
    {-15, 35},  // abductions
    {-5, 35},
    {-70, 75},
    {-35, 25},  // palm arch, wrist flex/abd
}};

// Sensors whose resistance falls as they bend, so the reading goes down.
constexpr std::array<bool, kSensorCount> kInverted = {false, false, false, false, false, false,
                                                      false, false, false, false, false, true,
                                                      false, true,  false, false, false, true};

}  // namespace

std::array<double, kSensorCount> sensor_angles_deg(const HandPosture& posture,
                                                   double cross_coupling) {
  const auto& a = posture.angles_deg;
  auto mcp_mean = [&](int f0, int f1) { return 0.5 * (a[f0] + a[f1]); };
  // c(k): a neighbour's share; c(1) * x is exactly 1 * x, so the sample's glove is unchanged.
  auto c = [&](double share) { return cross_coupling * share; };
  return {
      a[kThumbRoll] + c(0.10) * a[kThumbAbd],
      a[kThumbMcp] + c(0.05) * a[kThumbRoll],
      a[kThumbIp] + c(0.08) * a[kThumbMcp],
      a[kIndexMcp] + c(0.06) * a[kMiddleMcp] + c(0.03) * a[kIndexPip],
      a[kIndexPip] + c(0.08) * a[kIndexMcp] + c(0.10) * a[kIndexDip],
      a[kMiddleMcp] + c(0.04) * (a[kIndexMcp] + a[kRingMcp]) + c(0.03) * a[kMiddlePip],
      a[kMiddlePip] + c(0.08) * a[kMiddleMcp] + c(0.10) * a[kMiddleDip],
      a[kRingMcp] + c(0.04) * (a[kMiddleMcp] + a[kLittleMcp]) + c(0.03) * a[kRingPip],
      a[kRingPip] + c(0.08) * a[kRingMcp] + c(0.10) * a[kRingDip],
      a[kLittleMcp] + c(0.06) * a[kRingMcp] + c(0.03) * a[kLittlePip],
      a[kLittlePip] + c(0.08) * a[kLittleMcp] + c(0.10) * a[kLittleDip],
      a[kThumbAbd] - 0.3 * a[kIndexAbd] + c(0.10) * a[kThumbRoll] + c(0.04) * a[kIndexMcp],
      a[kIndexAbd] - a[kMiddleAbd] + c(0.05) * mcp_mean(kIndexMcp, kMiddleMcp),
      a[kMiddleAbd] - a[kRingAbd] + c(0.05) * mcp_mean(kMiddleMcp, kRingMcp),
      a[kRingAbd] - a[kLittleAbd] + c(0.05) * mcp_mean(kRingMcp, kLittleMcp),
      a[kPalmArch] + c(0.12) * a[kLittleMcp] + c(0.05) * a[kThumbRoll],
      a[kWristFlex] + c(0.05) * a[kWristAbd],
      a[kWristAbd] + c(0.08) * a[kWristFlex],
  };
}

double response(const SensorCurve& curve, double angle_deg) {
  const double s = curve.saturation_deg;
  return curve.offset + curve.gain * (s * std::tanh(angle_deg / s) +
                                      curve.curvature * angle_deg * std::abs(angle_deg) / 100.0);
}

std::vector<SensorCurve> make_curves(std::mt19937_64& rng, const HandDesign& design) {
  std::vector<SensorCurve> curves(kSensorCount);
  for (int i = 0; i < kSensorCount; ++i) {
    const double lo = kRange[i][0], hi = kRange[i][1];
    const double reach = std::max(std::abs(lo), std::abs(hi));
    SensorCurve& c = curves[i];
    c.saturation_deg = 1.3 * reach;
    c.curvature = sample_random::uniform(rng, -0.04, 0.04);
    if (design.sensors == SensorDesign::linear) {
      c.saturation_deg = 1e6 * reach;  // tanh(a/s)·s = a to rounding
      c.curvature = 0.0;
    } else if (design.sensors == SensorDesign::saturating) {
      c.saturation_deg = sample_random::uniform(rng, 0.55, 0.8) * reach;
    }
    c.gain = 1.0;
    c.offset = 0.0;
    const double h_lo = response(c, lo), h_hi = response(c, hi);
    const double magnitude =
        sample_random::uniform(rng, design.range_use_min, design.range_use_max) * 240.0 /
        (h_hi - h_lo);
    const double margin = sample_random::uniform(rng, 8.0, 25.0);
    c.gain = kInverted[i] ? -magnitude : magnitude;
    c.offset = (kInverted[i] ? 255.0 - margin : margin) - c.gain * h_lo;
  }
  return curves;
}

double quantise(double value, double noise_counts, std::mt19937_64& rng) {
  const double noisy = value + noise_counts * sample_random::normal(rng);
  return std::clamp(std::round(noisy), 0.0, 255.0);
}

}  // namespace glovebake::sample_glove
