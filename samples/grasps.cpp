#include "samples/grasps.h"

#include <algorithm>
#include <cassert>
#include <initializer_list>
#include <limits>

namespace glovebake::sample_grasps {
namespace {

constexpr double kFollow = std::numeric_limits<double>::quiet_NaN();

// wrist flex, wrist abd, palm arch | thumb roll, abd, mcp, ip | per finger: abd, mcp, pip, dip
// (index, middle, ring, little), degrees, in Dof order.
Grasp grasp(std::string name, std::initializer_list<double> deg) {
  assert(deg.size() == kDofCount);  // a short list would silently zero-fill an std::array
  Grasp g;
  g.name = std::move(name);
  std::copy(deg.begin(), deg.end(), g.posture.angles_deg.begin());
  return g;
}

std::vector<Grasp> make_grasps() {
  const double F = kFollow;
  // clang-format off
  //     wrist flex, abd, palm arch; thumb roll, abd, mcp, ip
  //     per finger (index, middle, ring, little): abd, mcp, pip, dip
  return {
      grasp("cylinder_30_power", { 10,  -5,  15,    50,  10,  35,  40,
          0,  65,  90,   F,     0,  70,  92,   F,    -2,  72,  90,   F,    -4,  75,  85,   F}),
      grasp("cylinder_50_power", {  5,  -3,  12,    45,  20,  25,  30,
          2,  50,  70,   F,     0,  55,  72,   F,    -3,  58,  70,   F,    -6,  62,  68,   F}),
      grasp("cylinder_80_power", {  0,   0,   8,    35,  30,  15,  20,
          4,  35,  45,   F,     0,  38,  48,   F,    -4,  40,  45,   F,    -8,  42,  42,   F}),
      grasp("sphere_40",         { 25,   0,  14,    55,  15,  30,  35,
          6,  45,  55,   F,     0,  48,  60,   F,    -6,  50,  58,   F,   -12,  52,  55,   F}),
      grasp("sphere_70",         {  5,   3,  18,    45,  30,  15,  20,
         12,  30,  35,   F,     2,  32,  38,   F,    -8,  34,  36,   F,   -16,  36,  32,   F}),
      grasp("disk_100",          {-20,   0,  10,    30,  38,   5,  10,
         16,  20,  20,   F,     4,  18,  22,   F,   -10,  20,  22,   F,   -20,  22,  20,   F}),
      grasp("pinch_small",       { 10,   5,   5,    55,  20,  25,  15,
         -2,  50,  65,  35,     0,  35,  50,   F,     0,  40,  55,   F,    -2,  45,  55,   F}),
      grasp("tripod",            {  5,   0,   6,    50,  22,  22,  12,
          4,  45,  50,  20,    -2,  50,  45,  20,    -4,  55,  70,   F,    -6,  60,  75,   F}),
      grasp("lateral_pinch",     {  0,  -5,   8,    15,   0,  20,  35,
          2,  55,  80,  45,     0,  65,  90,   F,    -2,  70,  90,   F,    -4,  75,  88,   F}),
      grasp("hook",              {-30,  -8,  10,     5,   5,   0,   5,
          0,  10,  85,  55,     0,  12,  88,  60,    -2,  15,  85,  58,    -4,  18,  80,  55}),
      grasp("flat_hand",         { -5,   2,   2,     5,   5,   3,  -5,
          3,   2,   3,   F,     0,   0,   2,   F,    -3,   2,   3,   F,    -5,   3,   2,   F}),
      grasp("fist",              { 10,  -8,  20,    40,   5,  45,  50,
          0,  85, 100,   F,     0,  88, 102,   F,    -2,  90,  98,   F,    -4,  92,  95,   F}),
      grasp("plate_pinch",       { 10,   0,   5,    55,  25,  10,   5,
          0,  45,  10,   5,     0,  48,  10,   5,    -1,  50,  12,   6,    -2,  52,  15,   8}),
      grasp("spread_hand",       {-25,   5,   0,     0,  40,  -5, -10,
         18, -10,   2,   0,     3, -12,   0,   0,   -10, -10,   2,   0,   -22,  -5,   3,   0}),
      grasp("pen_grip",          { 30, -10,   8,    50,  18,  20,  10,
          2,  40,  40,  10,    -2,  45,  55,  25,    -4,  65,  85,   F,    -6,  70,  90,   F}),
      grasp("ring_grip",         {  0,   0,   4,    55,  25,  20,  30,
          0,  55,  60,  40,    -2,  20,  25,   F,    -4,  15,  20,   F,    -8,  12,  15,   F}),
  };
  // clang-format on
}

}  // namespace

const std::vector<Grasp>& example_grasps() {
  static const std::vector<Grasp> grasps = make_grasps();
  return grasps;
}

const Grasp& evaluation_grasp() {
  const double F = kFollow;
  // clang-format off
  static const Grasp bottle = grasp("bottle_60", { 15, -12,  12,    42,  24,  22,  28,
          3,  45,  60,   F,     0,  50,  62,   F,    -3,  52,  62,   F,    -7,  56,  60,   F});
  // clang-format on
  return bottle;
}

HandPosture fist_posture() {
  HandPosture fist = example_grasps()[11].posture;
  for (int dip : {kIndexDip, kMiddleDip, kRingDip, kLittleDip}) fist.angles_deg[dip] = 70.0;
  return fist;
}

}  // namespace glovebake::sample_grasps
