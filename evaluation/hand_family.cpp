#include "evaluation/hand_family.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string_view>
#include <thread>

#include "core/motion.h"
#include "evaluation/dense_error.h"
#include "posing/calibrate.h"
#include "posing/coverage.h"
#include "posing/pose.h"
#include "samples/sample_random.h"

namespace glovebake {
namespace {

constexpr std::uint64_t kFamilyStream = 401;  // + family index: the draw of its hands
constexpr std::uint64_t kFamilyDenseStream = 302;
constexpr std::uint64_t kFloorStream = 303;  // the exact examples of the floor reference

using sample_random::uniform;

std::string fixed(double v, int digits = 2) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

// Per segment, the sensors that drive it and its ancestors.
std::vector<std::vector<int>> chain_sensors(const HandRig& rig) {
  std::vector<std::vector<int>> out(rig.segments.size());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    for (int k = int(n); k >= 0; k = rig.segments[std::size_t(k)].parent) {
      if (rig.segments[std::size_t(k)].sensor >= 0)
        out[n].push_back(rig.segments[std::size_t(k)].sensor);
    }
  }
  return out;
}

// Ranks 0 .. n − 1 (ties in input order: the values are continuous).
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size(); ++i) r[order[i]] = double(i);
  return r;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= double(a.size()), mb /= double(b.size());
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

// FamilyHand's spread figures for `model` over the dense postures, against `error_mm`: per
// segment (from 1, the root has none) and posture, its markers' mean error as posed.
void spread_against_truth(const HandModel& model, const std::vector<DensePosture>& dense,
                          const std::vector<std::vector<double>>& error_mm, FamilyHand& out) {
  const HandRig& rig = model.rig;
  const SpreadModel spread = spread_model(model);
  const std::size_t segments = rig.segments.size();
  std::vector<std::vector<double>> spread_mm(segments);
  std::vector<double> s(segments);
  for (const DensePosture& p : dense) {
    completion_spread_mm(spread, model, p.phi, s);
    for (std::size_t n = 1; n < segments; ++n) spread_mm[n].push_back(s[n]);
  }
  double sum = 0.0;
  std::vector<std::pair<double, double>> pooled;
  for (std::size_t n = 1; n < segments; ++n) {
    sum += correlation(ranks(spread_mm[n]), ranks(error_mm[n]));
    for (std::size_t i = 0; i < spread_mm[n].size(); ++i)
      pooled.push_back({spread_mm[n][i], error_mm[n][i]});
  }
  out.spread_rank_correlation = sum / double(segments - 1);
  std::sort(pooled.begin(), pooled.end());
  const std::size_t quarter = std::max<std::size_t>(1, pooled.size() / 4);
  double low = 0.0, high = 0.0;
  for (std::size_t i = 0; i < quarter; ++i) {
    low += pooled[i].second;
    high += pooled[pooled.size() - 1 - i].second;
  }
  out.spread_quartile_ratio = low > 0.0 ? high / low : 0.0;
}

FamilyHand evaluate_hand(const SampleOptions& options, int dense_count, int floor_examples) {
  const SampleHand hand(options);
  const HandRig& rig = hand.rig();
  std::vector<PostureExample> examples;
  for (const SampleExample& e : hand.examples()) examples.push_back(e.example);
  const std::vector<DensePosture> dense =
      dense_postures(hand, dense_count, options.seed, kFamilyDenseStream, PostureDraw::free);

  // The examples' range per sensor, and per posture which sensors read outside it.
  const std::size_t sensors = rig.sensors.size();
  std::vector<double> lo(sensors, INFINITY), hi(sensors, -INFINITY);
  for (const PostureExample& e : examples) {
    for (std::size_t s = 0; s < sensors; ++s) {
      lo[s] = std::min(lo[s], e.phi[s]);
      hi[s] = std::max(hi[s], e.phi[s]);
    }
  }
  FamilyHand out;
  out.sample = options;
  std::vector<std::vector<bool>> outside(dense.size(), std::vector<bool>(sensors));
  std::size_t postures_outside = 0;
  for (std::size_t p = 0; p < dense.size(); ++p) {
    bool any = false;
    for (std::size_t s = 0; s < sensors; ++s) {
      outside[p][s] = dense[p].phi[s] < lo[s] || dense[p].phi[s] > hi[s];
      any = any || outside[p][s];
    }
    postures_outside += any;
  }
  out.postures_out_of_range = double(postures_outside) / double(dense.size());
  const auto chains = chain_sensors(rig);

  std::vector<std::string> negative_digit(examples.size());
  for (std::size_t k = 0; k < examples.size(); ++k) {
    if (hand.examples()[k].negative) negative_digit[k] = hand.examples()[k].negative_finger;
  }
  out.negatives = std::size_t(std::count_if(negative_digit.begin(), negative_digit.end(),
                                            [](const std::string& d) { return !d.empty(); }));

  // The references: the same grasps recorded perfectly, and many exact examples.
  std::vector<PostureExample> clean, exact;
  {
    SampleOptions perfect = options;
    perfect.reproduction_error_deg = 0.0;
    perfect.negative_examples = 0;
    perfect.marker_noise_mm = 0.0;
    const SampleHand recorded_perfectly(perfect);
    for (const SampleExample& e : recorded_perfectly.examples()) clean.push_back(e.example);
    auto rng = sample_random::stream(options.seed, kFloorStream);
    for (int k = 0; k < floor_examples; ++k) {
      const HandPosture posture = hand.free_posture(rng);
      PostureExample e;
      e.name = "exact_" + std::to_string(k);
      e.phi = hand.glove_counts(posture, rng, hand.random_approach(rng));
      e.markers_mm = hand.true_markers_mm(posture);
      exact.push_back(std::move(e));
    }
  }

  // Posed markers per method over the postures, posture-major (for the recording's noise).
  std::array<std::vector<Eigen::Vector3d>, kFamilyMethods.size()> posed;
  for (std::size_t method = 0; method < kFamilyMethods.size(); ++method) {
    CalibrateOptions calibration;
    calibration.method = method == 0 ? CompletionMethod::linear : CompletionMethod::automatic;
    calibration.reject = method <= 1 ? RejectMode::none : RejectMode::automatic;
    const std::vector<PostureExample>& used = method == 3 ? clean : method == 4 ? exact : examples;
    const HandModel model = calibrate(rig, used, calibration);
    const bool references = method >= 3;  // no negatives of this hand's examples in them

    // The digits whose negative example the model still uses (not rejected on that digit).
    std::vector<std::string> used_negatives;
    for (std::size_t k = 0; k < examples.size() && !references; ++k) {
      if (negative_digit[k].empty()) continue;
      bool rejected = false;
      for (const NegativeFinding& f : model.rejected) {
        rejected = rejected ||
                   (f.example == k &&
                    negative_changes(negative_digit[k], rig.segments[std::size_t(f.segment)].name));
      }
      if (!rejected) used_negatives.push_back(negative_digit[k]);
    }
    if (method == 2) {
      for (std::size_t k = 0; k < examples.size(); ++k) {
        if (negative_digit[k].empty()) continue;
        for (const Segment& s : rig.segments)
          out.true_pairs += negative_changes(negative_digit[k], s.name);
      }
      out.flagged = model.rejected.size();
      for (const NegativeFinding& f : model.rejected) {
        out.hits +=
            !negative_digit[f.example].empty() &&
            negative_changes(negative_digit[f.example], rig.segments[std::size_t(f.segment)].name);
      }
    }

    std::vector<double> all, in_range, out_of_range;
    std::vector<RigidMotion> world(rig.segments.size());
    double largest = -1.0;
    FamilyMethodError& result = out.methods[method];
    std::vector<std::vector<double>> segment_error_mm(rig.segments.size());  // for the spread
    for (std::size_t p = 0; p < dense.size(); ++p) {
      pose_frame(model.completion, dense[p].phi, world);
      for (std::size_t n = 0; n < rig.segments.size(); ++n) {
        bool chain_outside = false;
        for (int s : chains[n]) chain_outside = chain_outside || outside[p][std::size_t(s)];
        double segment_sum = 0.0;
        for (int m : rig.segments[n].markers) {
          const Eigen::Vector3d at = world[n].apply(rig.reference_mm[std::size_t(m)]);
          posed[method].push_back(at);
          const double e = (at - dense[p].truth_mm[std::size_t(m)]).norm();
          segment_sum += e;
          all.push_back(e);
          (chain_outside ? out_of_range : in_range).push_back(e);
          if (e > largest) {
            largest = e;
            result.max_segment = rig.segments[n].name;
            result.max_out_of_range = chain_outside;
            result.max_on_negative = std::any_of(
                used_negatives.begin(), used_negatives.end(),
                [&](const std::string& d) { return negative_changes(d, rig.segments[n].name); });
          }
        }
        if (n > 0)
          segment_error_mm[n].push_back(segment_sum / double(rig.segments[n].markers.size()));
      }
    }
    result.all = summarise(all);
    result.in_range = summarise(in_range);
    result.out_of_range = summarise(out_of_range);
    if (method == 2) spread_against_truth(model, dense, segment_error_mm, out);
  }

  // What the recording's errors move: each method fitted to the 16 grasps as recorded and as
  // recorded perfectly, the mean distance between the two posed markers (the paper's line
  // refitted here; the default's perfect fit is the reference above).
  CalibrateOptions line;
  line.method = CompletionMethod::linear;
  const HandModel line_clean = calibrate(rig, clean, line);
  std::vector<RigidMotion> world(rig.segments.size());
  std::size_t i = 0;
  for (const DensePosture& p : dense) {
    pose_frame(line_clean.completion, p.phi, world);
    for (std::size_t n = 0; n < rig.segments.size(); ++n) {
      for (int m : rig.segments[n].markers) {
        const Eigen::Vector3d at = world[n].apply(rig.reference_mm[std::size_t(m)]);
        out.linear_noise_mm += (posed[0][i] - at).norm();
        out.default_noise_mm += (posed[2][i] - posed[3][i]).norm();
        ++i;
      }
    }
  }
  out.linear_noise_mm /= double(i);
  out.default_noise_mm /= double(i);
  return out;
}

const char* joint_name(JointDesign d) {
  switch (d) {
    case JointDesign::sliding:
      return "sliding";
    case JointDesign::hinge:
      return "hinge";
    case JointDesign::rolling:
      return "rolling";
  }
  return "?";
}

const char* sensor_name(SensorDesign d) {
  switch (d) {
    case SensorDesign::curved:
      return "curved";
    case SensorDesign::linear:
      return "linear";
    case SensorDesign::saturating:
      return "saturating";
  }
  return "?";
}

double ratio(const ErrorSummary& a, const ErrorSummary& b, double ErrorSummary::*field) {
  return a.*field / b.*field;
}

// The "What keeps a hand from the goal" section: for each hand that misses the goal the first
// limit that holds, judged by the two references (the default on perfect recordings of the 16
// grasps, and on the floor's exact examples).
void write_goal_limits(std::ostringstream& out, const std::vector<FamilyResult>& families,
                       const FamilyOptions& options) {
  const auto misses = [](const FamilyHand& h, std::size_t m) {
    return ratio(h.methods[m].all, h.methods[0].all, &ErrorSummary::mean_mm) > 0.5 ||
           ratio(h.methods[m].all, h.methods[0].all, &ErrorSummary::max_mm) > 0.5;
  };
  enum Limit { kGlove, kExamples, kNegative, kRecording, kLimits };
  std::array<std::size_t, kLimits> count{}, mean_only{}, max_only{};
  std::size_t missing = 0, noise_over_half = 0;
  double recording_line_noise = 0, recording_default_noise = 0, recording_noise_ratio = 0;
  for (const FamilyResult& f : families) {
    for (const FamilyHand& h : f.hands) {
      const bool mean_miss =
          ratio(h.methods[2].all, h.methods[0].all, &ErrorSummary::mean_mm) > 0.5;
      const bool max_miss = ratio(h.methods[2].all, h.methods[0].all, &ErrorSummary::max_mm) > 0.5;
      if (!mean_miss && !max_miss) continue;
      ++missing;
      const Limit limit = misses(h, 4)                   ? kGlove
                          : misses(h, 3)                 ? kExamples
                          : h.methods[2].max_on_negative ? kNegative
                                                         : kRecording;
      ++count[limit];
      if (limit == kRecording) {
        const double noise_ratio = h.default_noise_mm / h.methods[0].all.mean_mm;
        recording_line_noise += h.linear_noise_mm;
        recording_default_noise += h.default_noise_mm;
        recording_noise_ratio += noise_ratio;
        noise_over_half += noise_ratio > 0.5;
      }
      mean_only[limit] += mean_miss && !max_miss;
      max_only[limit] += max_miss && !mean_miss;
    }
  }
  static constexpr std::array<std::string_view, kLimits> kLimitNames = {
      "the glove: the default misses it even on exact examples (the floor)",
      "16 examples: it meets it on exact examples, not on the 16 perfectly recorded grasps",
      "a negative example not found: its largest error on a digit whose negative it used",
      "the recording: it meets it on the 16 perfectly recorded grasps (re-grasp error, marker "
      "noise, negatives)"};
  out << "### What keeps a hand from the goal\n\n"
      << "Each of the " << missing << " hands that miss the goal, by the first of these that "
      << "holds (the references of the method table below: the default on the same 16 grasps "
         "recorded perfectly, and on "
      << options.floor_examples << " exact examples).\n\n"
      << "| limit | hands | only the mean misses | only the max misses |\n|---|---:|---:|---:|\n";
  for (std::size_t l = 0; l < kLimits; ++l) {
    out << "| " << kLimitNames[l] << " | " << count[l] << " | " << mean_only[l] << " | "
        << max_only[l] << " |\n";
  }
  if (const double n = double(count[kRecording]); n > 0) {
    out << "\nOn the " << count[kRecording]
        << " hands the recording limits, its errors alone (the default fitted to the grasps as "
           "recorded and as recorded perfectly) move the default's markers by "
        << fixed(recording_default_noise / n, 1) << " mm on average, the paper's line's by "
        << fixed(recording_line_noise / n, 1) << " mm: " << fixed(recording_noise_ratio / n)
        << " x the line's own mean error, more than 0.5 x on " << noise_over_half
        << " of them. The more a model can follow, the more of the re-grasp error it follows.\n";
  }
  out << "\n";
}

}  // namespace

std::vector<HandFamily> hand_families() {
  return {
      {"hinge joints, linear sensors", JointDesign::hinge, SensorDesign::linear},
      {"hinge joints, saturating sensors", JointDesign::hinge, SensorDesign::saturating},
      {"sliding joints, curved sensors (the sample's design)", JointDesign::sliding,
       SensorDesign::curved},
      {"sliding joints, saturating sensors", JointDesign::sliding, SensorDesign::saturating},
      {"rolling joints, linear sensors", JointDesign::rolling, SensorDesign::linear},
      {"rolling joints, curved sensors", JointDesign::rolling, SensorDesign::curved},
      {"every design drawn per hand", std::nullopt, std::nullopt},
  };
}

SampleOptions draw_family_hand(const HandFamily& family, std::size_t family_index, int hand) {
  assert(hand >= 0);
  auto rng = sample_random::stream(std::uint64_t(hand) + 1, kFamilyStream + family_index);
  SampleOptions o;
  o.seed = 1000 * (family_index + 1) + std::uint64_t(hand);
  HandDesign& d = o.design;
  const JointDesign joints[] = {JointDesign::sliding, JointDesign::hinge, JointDesign::rolling};
  const SensorDesign responses[] = {SensorDesign::curved, SensorDesign::linear,
                                    SensorDesign::saturating};
  d.joints = family.joints.value_or(joints[sample_random::uniform_index(rng, 3)]);
  d.sensors = family.sensors.value_or(responses[sample_random::uniform_index(rng, 3)]);
  d.size_scale = uniform(rng, 0.85, 1.15);
  for (double& s : d.digit_length_scale) s = uniform(rng, 0.9, 1.1);
  d.left = uniform(rng) < 0.5;
  d.dip_variation_deg = uniform(rng, 0.0, 12.0);
  d.cross_coupling = uniform(rng, 0.0, 2.0);
  d.hysteresis_counts = uniform(rng, 0.0, 4.0);
  d.range_use_min = uniform(rng, 0.35, 0.8);
  d.range_use_max = d.range_use_min + uniform(rng, 0.05, 0.15);
  d.grasp_variation_deg = uniform(rng, 0.0, 6.0);
  d.thumb_negatives = true;
  o.reproduction_error_deg = uniform(rng, 1.0, 5.0);
  o.glove_noise_counts = uniform(rng, 0.2, 2.0);
  o.marker_noise_mm = uniform(rng, 0.0, 1.0);
  o.tremor_deg = uniform(rng, 0.1, 0.5);
  o.negative_examples = sample_random::uniform_index(rng, 5);
  return o;
}

std::vector<FamilyResult> compute_families(const FamilyOptions& options) {
  const int hands = options.hands;
  assert(hands >= 1 && options.dense_postures >= 1 && options.floor_examples >= 2 &&
         options.threads >= 1);
  const std::vector<HandFamily> families = hand_families();
  std::vector<FamilyResult> out(families.size());
  std::vector<std::pair<std::size_t, int>> jobs;
  for (std::size_t f = 0; f < families.size(); ++f) {
    out[f].family = families[f];
    out[f].hands.resize(std::size_t(hands));
    for (int h = 0; h < hands; ++h) jobs.push_back({f, h});
  }
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      const auto [f, h] = jobs[j];
      out[f].hands[std::size_t(h)] = evaluate_hand(draw_family_hand(families[f], f, h),
                                                   options.dense_postures, options.floor_examples);
    }
  };
  std::vector<std::thread> workers;
  for (unsigned t = 1; t < options.threads; ++t) workers.emplace_back(work);
  work();
  for (std::thread& w : workers) w.join();
  return out;
}

std::string format_families_markdown(const std::vector<FamilyResult>& families,
                                     const FamilyOptions& options, double sample_worst_mean_ratio,
                                     double sample_worst_max_ratio) {
  const int dense_count = options.dense_postures;
  assert(!families.empty() && !families[0].hands.empty());
  std::ostringstream out;
  const std::size_t hands_per_family = families[0].hands.size();
  out << "## Hand families\n\n"
      << "Hands of designs the methods were not tuned on (evaluation/hand_family.h): per family "
         "a joint design (`hinge`: pure rotation about a fixed axis; `sliding`: the sample's "
         "centres that slide with flexion; `rolling`: 2.2 x the slide and a flexion axis that "
         "turns with flexion) and a sensor response (`linear`, `curved`: the sample's, "
         "`saturating`: tanh saturation inside the working range), and per hand, drawn: size "
         "0.85-1.15, digit lengths ±10 %, left or right, DIP-PIP coupling 0-12°, cross-coupling "
         "of the sensors 0-2x the sample's, hysteresis 0-4 counts, 35-95 % of the 8-bit range "
         "used, the performer's own variation of each grasp 0-6°, re-grasp error 1-5°, glove "
         "noise 0.2-2 counts, marker noise 0-1 mm, tremor 0.1-0.5°, 0-4 negative examples on "
         "any digit. "
      << hands_per_family
      << " hands per family, the 16 examples each calibrated without "
         "curation, then "
      << dense_count
      << " free postures per hand (`SampleHand::free_posture`: between and up to 30 % beyond "
         "two examples, 3° sd, within the joints' anatomical ranges), errors over all markers. "
         "Ratio = the default (`auto --reject auto`) / the paper's `linear` on the same hand; "
         "per family the mean over its hands and the worst hand.\n\n"
      << "| family | hands | mean ratio (mean / worst) | p95 ratio (mean / worst) | max ratio "
         "(mean / worst) | hands ≤ 0.5 mean and max | default mean mm (range) | default max "
         "mm (range) | postures outside the examples' range | floor: mean / max ratio, worst "
         "hand |\n"
      << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  double worst_mean = 0, worst_p95 = 0, worst_max = 0;
  std::string worst_mean_at, worst_max_at;
  std::size_t all_hands = 0, all_meeting = 0;
  for (const FamilyResult& f : families) {
    double sum_mean = 0, sum_p95 = 0, sum_max = 0, fam_mean = 0, fam_p95 = 0, fam_max = 0;
    double lo_mean = INFINITY, hi_mean = 0, lo_max = INFINITY, hi_max = 0, outside = 0;
    double floor_mean = 0, floor_max = 0;  // the 150-exact-examples reference, worst hand
    std::size_t meeting = 0;
    for (std::size_t h = 0; h < f.hands.size(); ++h) {
      const FamilyHand& hand = f.hands[h];
      const ErrorSummary& base = hand.methods[0].all;
      const ErrorSummary& def = hand.methods[2].all;
      const double rm = ratio(def, base, &ErrorSummary::mean_mm);
      const double rp = ratio(def, base, &ErrorSummary::p95_mm);
      const double rx = ratio(def, base, &ErrorSummary::max_mm);
      sum_mean += rm, sum_p95 += rp, sum_max += rx;
      fam_mean = std::max(fam_mean, rm), fam_p95 = std::max(fam_p95, rp);
      fam_max = std::max(fam_max, rx);
      const std::string where = f.family.name + ", hand " + std::to_string(h) + " (seed " +
                                std::to_string(hand.sample.seed) + ")";
      if (rm > worst_mean) worst_mean = rm, worst_mean_at = where;
      if (rx > worst_max) worst_max = rx, worst_max_at = where;
      worst_p95 = std::max(worst_p95, rp);
      meeting += rm <= 0.5 && rx <= 0.5;
      lo_mean = std::min(lo_mean, def.mean_mm), hi_mean = std::max(hi_mean, def.mean_mm);
      lo_max = std::min(lo_max, def.max_mm), hi_max = std::max(hi_max, def.max_mm);
      outside += hand.postures_out_of_range / double(f.hands.size());
      floor_mean = std::max(floor_mean, ratio(hand.methods[4].all, base, &ErrorSummary::mean_mm));
      floor_max = std::max(floor_max, ratio(hand.methods[4].all, base, &ErrorSummary::max_mm));
    }
    const double n = double(f.hands.size());
    all_hands += f.hands.size(), all_meeting += meeting;
    out << "| " << f.family.name << " | " << f.hands.size() << " | " << fixed(sum_mean / n) << " / "
        << fixed(fam_mean) << " | " << fixed(sum_p95 / n) << " / " << fixed(fam_p95) << " | "
        << fixed(sum_max / n) << " / " << fixed(fam_max) << " | " << meeting << " | "
        << fixed(lo_mean, 1) << "-" << fixed(hi_mean, 1) << " | " << fixed(lo_max, 1) << "-"
        << fixed(hi_max, 1) << " | " << fixed(100.0 * outside, 0) << " % | " << fixed(floor_mean)
        << " / " << fixed(floor_max) << " |\n";
  }
  out << "| the sample settings below (6, within the examples' range) | 6 | – / "
      << fixed(sample_worst_mean_ratio) << " | – | – / " << fixed(sample_worst_max_ratio)
      << " | – | – | – | – | – |\n\n"
      << "Floor: the default calibrated on " << options.floor_examples
      << " exact examples of the same hand (free postures, their true markers, the glove's "
         "own noisy reading) against `linear` on the 16: what the default's models reach with "
         "perfect recordings, the error no better recording or fit of 16 examples removes "
         "(the unmeasured DIP, cross-coupling, hysteresis, quantisation, saturation). Where a "
         "hand's floor is above 0.5, that hand cannot meet the goal this way.\n\n";
  out << "**Worst case over all " << all_hands << " hands:** mean ratio " << fixed(worst_mean)
      << " (" << worst_mean_at << "), p95 ratio " << fixed(worst_p95) << ", max ratio "
      << fixed(worst_max) << " (" << worst_max_at << "). " << all_meeting << " of " << all_hands
      << " hands meet the goal (mean and max ≤ 0.5 x `linear`).\n\n";

  write_goal_limits(out, families, options);

  // Method comparison: linear / auto / default, means over all hands.
  out << "### Per method, over all hands\n\n"
      << "| method | mean ratio (mean / worst) | max ratio (mean / worst) | in-range mean mm | "
         "out-of-range mean mm |\n|---|---:|---:|---:|---:|\n";
  for (std::size_t m = 0; m < kFamilyMethods.size(); ++m) {
    double sm = 0, wm = 0, sx = 0, wx = 0, in = 0, outr = 0, n = 0;
    for (const FamilyResult& f : families) {
      for (const FamilyHand& h : f.hands) {
        const double rm = ratio(h.methods[m].all, h.methods[0].all, &ErrorSummary::mean_mm);
        const double rx = ratio(h.methods[m].all, h.methods[0].all, &ErrorSummary::max_mm);
        sm += rm, sx += rx, wm = std::max(wm, rm), wx = std::max(wx, rx);
        in += h.methods[m].in_range.mean_mm, outr += h.methods[m].out_of_range.mean_mm, n += 1;
      }
    }
    out << "| " << kFamilyMethods[m] << " | " << fixed(sm / n) << " / " << fixed(wm) << " | "
        << fixed(sx / n) << " / " << fixed(wx) << " | " << fixed(in / n) << " | " << fixed(outr / n)
        << " |\n";
  }
  out << "\nIn-range / out-of-range: marker samples whose segment's chain of driving sensors "
         "(its own and its ancestors') all read inside the examples' range in that posture, or "
         "not; the mean over hands of each hand's mean. The last two rows are references, not "
         "methods: the default fitted to the same 16 grasps recorded without re-grasp error, "
         "negatives or marker noise (the gap to the default's row is what the recording's "
         "errors cost), and to "
      << options.floor_examples << " exact examples (the floor).\n\n";

  // Where the maxima are.
  out << "### Where each hand's largest error is\n\n"
      << "Per method, over all hands: on which segment each hand's largest marker error falls, "
         "how many of those samples had a sensor of their chain outside the examples' range, "
         "and how many fell on a digit whose negative example the model still used.\n\n"
      << "| method | hands | out of range | on a used negative | segments (hands) |\n"
      << "|---|---:|---:|---:|---|\n";
  for (std::size_t m = 0; m < kFamilyMethods.size(); ++m) {
    std::map<std::string, int> at;
    int n = 0, outside = 0, negative = 0;
    for (const FamilyResult& f : families) {
      for (const FamilyHand& h : f.hands) {
        ++n;
        ++at[h.methods[m].max_segment];
        outside += h.methods[m].max_out_of_range;
        negative += h.methods[m].max_on_negative;
      }
    }
    std::vector<std::pair<int, std::string>> sorted;
    for (const auto& [segment, count] : at) sorted.push_back({-count, segment});
    std::sort(sorted.begin(), sorted.end());
    out << "| " << kFamilyMethods[m] << " | " << n << " | " << outside << " | " << negative
        << " | ";
    for (std::size_t i = 0; i < sorted.size(); ++i)
      out << (i ? ", " : "") << sorted[i].second << " " << -sorted[i].first;
    out << " |\n";
  }
  std::size_t pairs = 0, flagged = 0, hits = 0;
  for (const FamilyResult& f : families) {
    for (const FamilyHand& h : f.hands) pairs += h.true_pairs, flagged += h.flagged, hits += h.hits;
  }
  out << "\nNegative-example detection over all hands (`--reject auto`): " << hits << " of "
      << flagged << " flagged pairs true (precision "
      << (flagged ? fixed(double(hits) / double(flagged)) : std::string("–")) << "), " << hits
      << " of " << pairs << " true pairs found (recall "
      << (pairs ? fixed(double(hits) / double(pairs)) : std::string("–")) << ").\n\n";
  double rank_sum = 0, rank_lo = INFINITY, rank_hi = -INFINITY, ratio_sum = 0;
  double ratio_lo = INFINITY, ratio_hi = -INFINITY;
  for (const FamilyResult& f : families) {
    for (const FamilyHand& h : f.hands) {
      rank_sum += h.spread_rank_correlation / double(all_hands);
      ratio_sum += h.spread_quartile_ratio / double(all_hands);
      rank_lo = std::min(rank_lo, h.spread_rank_correlation);
      rank_hi = std::max(rank_hi, h.spread_rank_correlation);
      ratio_lo = std::min(ratio_lo, h.spread_quartile_ratio);
      ratio_hi = std::max(ratio_hi, h.spread_quartile_ratio);
    }
  }
  out << "Completion spread (the default's, as `bake` writes it per frame: `glovebake_spread`, "
         "docs/method.md) against the true error, per hand over its postures: the rank "
         "correlation per segment, averaged over segments, "
      << fixed(rank_sum) << " (" << fixed(rank_lo) << " to " << fixed(rank_hi)
      << "); the quarter of (posture, segment) samples with the most spread has "
      << fixed(ratio_sum, 1) << "x the true error of the quarter with the least ("
      << fixed(ratio_lo, 1) << "x to " << fixed(ratio_hi, 1) << "x).\n\n";
  // The hands furthest from the goal, with their designs.
  struct Worst {
    double key;
    const FamilyResult* family;
    std::size_t hand;
  };
  std::vector<Worst> worst;
  for (const FamilyResult& f : families) {
    for (std::size_t h = 0; h < f.hands.size(); ++h) {
      const FamilyHand& hand = f.hands[h];
      const double rm = ratio(hand.methods[2].all, hand.methods[0].all, &ErrorSummary::mean_mm);
      const double rx = ratio(hand.methods[2].all, hand.methods[0].all, &ErrorSummary::max_mm);
      worst.push_back({std::max(rm, rx), &f, h});
    }
  }
  std::stable_sort(worst.begin(), worst.end(),
                   [](const Worst& a, const Worst& b) { return a.key > b.key; });
  worst.resize(std::min<std::size_t>(worst.size(), 8));
  out << "### The hands furthest from the goal\n\n"
      << "| seed | joints, sensors | hand | size | re-grasp ° | negatives (found pairs) | "
         "hysteresis | range used | mean ratio | max ratio | perfectly recorded: mean / max | "
         "floor: mean / max | default max at |\n"
      << "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const Worst& w : worst) {
    const FamilyHand& h = w.family->hands[w.hand];
    const HandDesign& d = h.sample.design;
    const FamilyMethodError& def = h.methods[2];
    out << "| " << h.sample.seed << " | " << joint_name(d.joints) << ", " << sensor_name(d.sensors)
        << " | " << (d.left ? "left" : "right") << " | " << fixed(d.size_scale) << " | "
        << fixed(h.sample.reproduction_error_deg, 1) << " | " << h.negatives << " (" << h.hits
        << " of " << h.true_pairs << ") | " << fixed(d.hysteresis_counts, 1) << " | "
        << fixed(100.0 * (d.range_use_min + d.range_use_max) / 2.0, 0) << " % | "
        << fixed(ratio(def.all, h.methods[0].all, &ErrorSummary::mean_mm)) << " | "
        << fixed(ratio(def.all, h.methods[0].all, &ErrorSummary::max_mm)) << " | "
        << fixed(ratio(h.methods[3].all, h.methods[0].all, &ErrorSummary::mean_mm)) << " / "
        << fixed(ratio(h.methods[3].all, h.methods[0].all, &ErrorSummary::max_mm)) << " | "
        << fixed(ratio(h.methods[4].all, h.methods[0].all, &ErrorSummary::mean_mm)) << " / "
        << fixed(ratio(h.methods[4].all, h.methods[0].all, &ErrorSummary::max_mm)) << " | "
        << def.max_segment << (def.max_out_of_range ? ", out of range" : ", in range")
        << (def.max_on_negative ? ", used negative" : "") << " |\n";
  }
  out << "\n";
  return out.str();
}

}  // namespace glovebake
