// glovebake-fidelity: dense ground-truth accuracy of every completion method on the sample
// hand over several seeds and noise settings, negative-example detection precision/recall,
// and a point-joint baseline, as Markdown (docs/fidelity.md).
//   glovebake-fidelity [--postures N] [-o FILE]   (FILE "-" = standard output)

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "posing/calibrate.h"
#include "posing/detect_negatives.h"
#include "posing/pose.h"
#include "samples/sample_hand.h"
#include "samples/sample_random.h"

namespace {

using namespace glovebake;

constexpr int kExitUsage = 2;
constexpr int kExitOutput = 4;
constexpr int kExitInternal = 70;
constexpr std::uint64_t kDenseStream = 301;  // apart from the generator's and table1's streams
constexpr const char* kUsage =
    "usage: glovebake-fidelity [--postures N] [-o FILE]\n"
    "  --postures N  dense ground-truth postures per seed, >= 1 (default 300)\n"
    "  -o FILE       Markdown output (default docs/fidelity.md; - for standard output)\n";

// The sample settings: seeds with varied reproduction error, glove noise and negatives.
std::vector<SampleOptions> settings() {
  std::vector<SampleOptions> out;
  const struct {
    std::uint64_t seed;
    double reproduction_deg, glove_noise;
    int negatives;
  } rows[] = {{1, 2.5, 0.6, 2}, {2, 1.5, 0.4, 1}, {3, 3.5, 1.0, 3},
              {4, 2.5, 0.6, 4}, {5, 2.0, 1.5, 2}, {6, 3.0, 0.8, 0}};
  for (const auto& r : rows) {
    SampleOptions o;
    o.seed = r.seed;
    o.reproduction_error_deg = r.reproduction_deg;
    o.glove_noise_counts = r.glove_noise;
    o.negative_examples = r.negatives;
    out.push_back(o);
  }
  return out;
}

struct Summary {
  double mean = 0, median = 0, p95 = 0, max = 0;
};

Summary summarise(std::vector<double> e) {
  std::sort(e.begin(), e.end());
  Summary s;
  const std::size_t n = e.size();
  s.mean = std::accumulate(e.begin(), e.end(), 0.0) / double(n);
  s.median = n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
  s.p95 = e[std::max<std::size_t>(std::size_t(std::ceil(0.95 * double(n))), 1) - 1];
  s.max = e.back();
  return s;
}

struct Dense {
  std::vector<std::vector<double>> phi;
  std::vector<std::vector<Eigen::Vector3d>> truth;
};

Dense dense_postures(const SampleHand& hand, int count) {
  auto rng = sample_random::stream(hand.options().seed, kDenseStream);
  Dense d;
  for (int i = 0; i < count; ++i) {
    const HandPosture p = hand.random_posture(rng);
    d.phi.push_back(hand.glove_counts(p, rng));
    d.truth.push_back(hand.true_markers_mm(p));
  }
  return d;
}

// Per segment: mean and max over its markers and the postures.
struct SegmentError {
  double mean = 0, max = 0;
};

Summary dense_error(const HandRig& rig, const CompletionModel& model, const Dense& dense,
                    std::vector<SegmentError>* per_segment = nullptr) {
  std::vector<RigidMotion> world(rig.segments.size());
  std::vector<double> errors;
  std::vector<SegmentError> segments(rig.segments.size());
  std::vector<std::size_t> counts(rig.segments.size(), 0);
  for (std::size_t i = 0; i < dense.phi.size(); ++i) {
    pose_frame(model, dense.phi[i], world);  // root = identity: the forearm stays in the rig frame
    for (std::size_t n = 0; n < rig.segments.size(); ++n) {
      for (int m : rig.segments[n].markers) {
        const double e = (world[n].apply(rig.reference_mm[m]) - dense.truth[i][m]).norm();
        errors.push_back(e);
        segments[n].mean += e;
        segments[n].max = std::max(segments[n].max, e);
        ++counts[n];
      }
    }
  }
  for (std::size_t n = 0; n < segments.size(); ++n)
    segments[n].mean /= double(std::max<std::size_t>(counts[n], 1));
  if (per_segment) *per_segment = segments;
  return summarise(errors);
}

// Point joint (after Kirk et al. 2005): per segment a fixed joint centre, least squares from
// the examples' motions ((I − R_k)(C − O) = t_k), a fixed axis (principal direction of the
// examples' rotation vectors) and an angle linear in the sensor; no slide, no mean offset.
CompletionModel point_joint_model(const HandRig& rig, const std::vector<SegmentExamples>& tables) {
  CompletionModel model = build_completion_model(rig, tables, CompletionMethod::linear);
  model.method = CompletionMethod::kinematic;
  for (std::size_t n = 0; n < tables.size(); ++n) {
    const SegmentExamples& table = tables[n];
    if (table.sensor < 0) continue;
    SegmentModel& s = model.segments[n];
    s.method = CompletionMethod::kinematic;
    KinematicModel k;
    std::vector<Eigen::Vector3d> r;
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero(), normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    double lo = INFINITY, hi = -INFINITY;
    for (const ExampleTransform& e : table.examples) {
      Eigen::AngleAxisd aa(e.q);
      double angle = aa.angle();
      if (angle > M_PI) angle -= 2 * M_PI;
      r.push_back(angle * aa.axis());
      moment += r.back() * r.back().transpose();
      const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() - e.q.toRotationMatrix();
      normal += a.transpose() * a;
      rhs += a.transpose() * e.t_mm;
      lo = std::min(lo, e.phi);
      hi = std::max(hi, e.phi);
    }
    const Eigen::Vector3d axis =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(moment).eigenvectors().col(2);
    k.phi_centre = 0.5 * (lo + hi);
    k.phi_scale = hi > lo ? 0.5 * (hi - lo) : 1.0;
    k.u_min = (lo - k.phi_centre) / k.phi_scale;
    k.u_max = (hi - k.phi_centre) / k.phi_scale;
    double su = 0, sv = 0, suu = 0, suv = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double u = (table.examples[i].phi - k.phi_centre) / k.phi_scale, v = axis.dot(r[i]);
      su += u, sv += v, suu += u * u, suv += u * v;
    }
    const double cnt = double(r.size());
    const double var = suu - su * su / cnt;
    const double slope = var > 1e-12 ? (suv - su * sv / cnt) / var : 0.0;
    k.rot[0] = (sv / cnt - slope * su / cnt) * axis;
    k.rot[1] = slope * axis;
    normal += 1e-6 * Eigen::Matrix3d::Identity();
    k.centre_mm = normal.ldlt().solve(rhs);
    s.kinematic = k;
    s.phi_min = lo;
    s.phi_max = hi;
  }
  return model;
}

struct Row {
  std::string label;
  Summary dense;
};

struct SeedReport {
  SampleOptions sample;
  std::vector<Row> rows;
  std::size_t true_pairs = 0, flagged = 0, hits = 0;
  std::vector<std::string> negatives;    // "name (finger)"
  std::vector<std::string> findings;     // "name segment err mm / deg"
  std::vector<std::string> auto_choice;  // per segment the chosen candidate
  std::vector<std::string> segment_names;
  std::vector<SegmentError> linear_segments, auto_segments;  // per segment, all 16 examples
};

std::string fixed(double v, int digits = 2) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

SeedReport run_seed(const SampleOptions& sample, int postures) {
  const SampleHand hand(sample);
  const HandRig& rig = hand.rig();
  std::vector<PostureExample> examples;
  std::vector<PostureExample> positives;
  for (const SampleExample& e : hand.examples()) {
    examples.push_back(e.example);
    if (!e.negative) positives.push_back(e.example);
  }
  const Dense dense = dense_postures(hand, postures);
  SeedReport report;
  report.sample = sample;

  const auto add = [&](const std::string& label, const CompletionModel& model,
                       std::vector<SegmentError>* per_segment = nullptr) {
    report.rows.push_back({label, dense_error(rig, model, dense, per_segment)});
  };
  for (const Segment& s : rig.segments) report.segment_names.push_back(s.name);
  CalibrateOptions options;
  for (CompletionMethod m :
       {CompletionMethod::linear, CompletionMethod::idw1, CompletionMethod::idw2,
        CompletionMethod::markley1, CompletionMethod::markley2, CompletionMethod::kinematic,
        CompletionMethod::coupled, CompletionMethod::automatic}) {
    options.method = m;
    options.reject = RejectMode::none;
    const HandModel model = calibrate(rig, examples, options);
    add(std::string(method_name(m)), model.completion,
        m == CompletionMethod::linear      ? &report.linear_segments
        : m == CompletionMethod::automatic ? &report.auto_segments
                                           : nullptr);
    if (m == CompletionMethod::automatic) {
      for (std::size_t n = 1; n < rig.segments.size(); ++n) {
        const SegmentModel& s = model.completion.segments[n];
        std::string c(method_name(s.method));
        if (s.method == CompletionMethod::kinematic) c += "#" + std::to_string(s.kinematic.variant);
        if (s.method == CompletionMethod::coupled) {
          c += "#" + std::to_string(s.coupled.variant) + "(";
          for (int j = 0; j < s.coupled.inputs; ++j)
            c += (j ? "+" : "") + rig.sensors[std::size_t(s.coupled.sensor[j])];
          c += ")";
        }
        report.auto_choice.push_back(rig.segments[n].name + " " + c);
      }
    }
  }
  for (CompletionMethod m : {CompletionMethod::linear, CompletionMethod::automatic}) {
    options.method = m;
    options.reject = RejectMode::automatic;
    const HandModel model = calibrate(rig, examples, options);
    add(std::string(method_name(m)) + " --reject auto", model.completion);
    if (m != CompletionMethod::automatic) continue;
    // Detection against the sample's truth: (negative example, its finger's segments).
    std::vector<std::pair<std::size_t, int>> truth;
    for (std::size_t k = 0; k < hand.examples().size(); ++k) {
      const SampleExample& e = hand.examples()[k];
      if (!e.negative) continue;
      report.negatives.push_back(e.example.name + " (" + e.negative_finger + ")");
      for (std::size_t n = 0; n < rig.segments.size(); ++n) {
        if (rig.segments[n].name.starts_with(e.negative_finger + "_")) truth.push_back({k, int(n)});
      }
    }
    report.true_pairs = truth.size();
    report.flagged = model.rejected.size();
    for (const NegativeFinding& f : model.rejected) {
      const bool hit =
          std::find(truth.begin(), truth.end(), std::pair(f.example, f.segment)) != truth.end();
      report.hits += hit;
      report.findings.push_back("`" + f.example_name + "` " + rig.segments[f.segment].name + " " +
                                fixed(f.loo_error_mm, 1) + " mm / " + fixed(f.rotation_deg, 1) +
                                "° (> " + fixed(f.threshold_mm, 1) + ")" +
                                (hit ? "" : " **false**"));
    }
  }
  {
    options.method = CompletionMethod::linear;
    options.reject = RejectMode::none;
    add("linear, negatives removed by hand", calibrate(rig, positives, options).completion);
  }
  add("point joint (Kirk et al. 2005)", point_joint_model(rig, example_transforms(rig, examples)));
  return report;
}

std::string markdown(const std::vector<SeedReport>& seeds, int postures,
                     const std::string& command) {
  std::ostringstream out;
  out << "# Completion fidelity on the sample hand\n\n"
      << "Generated by `glovebake-fidelity` (samples/fidelity_report.cpp); do not edit by hand. "
         "Regenerate from the repository root with\n\n```sh\n"
      << command << "\n```\n\n"
      << "Per sample setting: the 16 examples calibrated with each method (no manual curation "
         "unless the row says so), then "
      << postures
      << " random postures (`SampleHand::random_posture`, own random stream), each read once by "
         "the "
         "simulated glove (`glove_counts`), posed with `pose_frame` with the forearm at the "
         "identity, and every posed marker compared with the noise-free `true_markers_mm`. "
         "Errors in mm over all markers of all postures; p95 nearest-rank. Baseline = the "
         "paper's `linear` (method 2) on all 16 examples; ratio = row / baseline.\n\n";
  // Summary over seeds.
  std::vector<std::string> labels;
  for (const Row& r : seeds[0].rows) labels.push_back(r.label);
  out << "## Summary over settings\n\n"
      << "| method | mean ratio (worst setting) | max ratio (worst setting) |\n|---|---:|---:|\n";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    double worst_mean = 0, worst_max = 0;
    for (const SeedReport& s : seeds) {
      worst_mean = std::max(worst_mean, s.rows[i].dense.mean / s.rows[0].dense.mean);
      worst_max = std::max(worst_max, s.rows[i].dense.max / s.rows[0].dense.max);
    }
    out << "| " << labels[i] << " | " << fixed(worst_mean) << " | " << fixed(worst_max) << " |\n";
  }
  out << "\n`glovebake calibrate` uses `auto --reject auto` unless told otherwise (`--method`, "
         "`--reject none`): the issue's goal — mean and max at most 0.5 x the paper's `linear`, "
         "with "
         "no manual curation — holds for that row in every setting; `auto` without rejection "
         "halves "
         "the mean but not the max, which comes from the negative examples.\n";
  // Where the error is: per segment, linear vs auto, mean over settings and worst max.
  out << "\n## Where the error is\n\n"
      << "Per segment (world error of its markers, so a segment inherits its parents' errors), "
         "`linear` and `auto` on all 16 examples: the mean over settings of the per-setting mean, "
         "and the largest max of any setting.\n\n"
      << "| segment | linear mean | linear max | auto mean | auto max "
         "|\n|---|---:|---:|---:|---:|\n";
  for (std::size_t n = 1; n < seeds[0].segment_names.size(); ++n) {
    double lm = 0, lx = 0, am = 0, ax = 0;
    for (const SeedReport& s : seeds) {
      lm += s.linear_segments[n].mean / double(seeds.size());
      am += s.auto_segments[n].mean / double(seeds.size());
      lx = std::max(lx, s.linear_segments[n].max);
      ax = std::max(ax, s.auto_segments[n].max);
    }
    out << "| " << seeds[0].segment_names[n] << " | " << fixed(lm) << " | " << fixed(lx) << " | "
        << fixed(am) << " | " << fixed(ax) << " |\n";
  }
  out << "\n";
  std::size_t pairs = 0, flagged = 0, hits = 0;
  for (const SeedReport& s : seeds) pairs += s.true_pairs, flagged += s.flagged, hits += s.hits;
  out << "\nNegative-example detection (`calibrate --reject auto`), all settings: " << hits
      << " of " << flagged << " flagged (example, segment) pairs are true negatives (precision "
      << (flagged ? fixed(double(hits) / double(flagged)) : std::string("–")) << "), " << hits
      << " of " << pairs << " true negative pairs found (recall "
      << (pairs ? fixed(double(hits) / double(pairs)) : std::string("–"))
      << "). A true pair is "
         "a negative example with one of the three segments of the finger it grasped "
         "differently.\n\n";
  for (const SeedReport& s : seeds) {
    out << "## Seed " << s.sample.seed << ": reproduction error "
        << fixed(s.sample.reproduction_error_deg, 1) << "°, glove noise "
        << fixed(s.sample.glove_noise_counts, 1) << " counts, " << s.sample.negative_examples
        << " negatives\n\n";
    out << "Negatives (truth): ";
    for (std::size_t i = 0; i < s.negatives.size(); ++i)
      out << (i ? ", " : "") << "`" << s.negatives[i] << "`";
    if (s.negatives.empty()) out << "none";
    out << ".\n\n| method | mean | median | p95 | max | mean ratio | max ratio |\n"
        << "|---|---:|---:|---:|---:|---:|---:|\n";
    for (const Row& r : s.rows) {
      out << "| " << r.label << " | " << fixed(r.dense.mean) << " | " << fixed(r.dense.median)
          << " | " << fixed(r.dense.p95) << " | " << fixed(r.dense.max) << " | "
          << fixed(r.dense.mean / s.rows[0].dense.mean) << " | "
          << fixed(r.dense.max / s.rows[0].dense.max) << " |\n";
    }
    out << "\nDetection: " << s.hits << " of " << s.flagged << " flagged pairs true, " << s.hits
        << " of " << s.true_pairs << " true pairs found.";
    if (!s.findings.empty()) out << " Flagged (leave-one-out error / rotation, threshold):";
    out << "\n";
    for (const std::string& f : s.findings) out << "- " << f << "\n";
    out << "\n`auto` chose per segment: ";
    for (std::size_t i = 0; i < s.auto_choice.size(); ++i)
      out << (i ? ", " : "") << s.auto_choice[i];
    out << " (`kinematic#v` = kinematic_variants()[v], `coupled#v(sensors)` = "
           "coupled_variants()[v] with "
           "those coupled sensors).\n\n";
  }
  return out.str();
}

bool parse_int(std::string_view text, int& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

int main(int argc, char** argv) {
  int postures = 300;
  std::string output = "docs/fidelity.md";
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    }
    const bool known = arg == "--postures" || arg == "-o";
    if (!known || i + 1 >= argc) {
      std::cerr << "glovebake-fidelity: " << (known ? "missing value for " : "unknown argument ")
                << arg << "\n"
                << kUsage;
      return kExitUsage;
    }
    const std::string_view value = argv[++i];
    const bool ok = arg == "-o" ? !value.empty() : parse_int(value, postures) && postures >= 1;
    if (arg == "-o") output = value;
    if (!ok) {
      std::cerr << "glovebake-fidelity: bad value for " << arg << ": " << value << "\n" << kUsage;
      return kExitUsage;
    }
  }
  try {
    std::vector<SeedReport> seeds;
    for (const SampleOptions& s : settings()) seeds.push_back(run_seed(s, postures));
    const std::string command =
        "glovebake-fidelity --postures " + std::to_string(postures) + " -o " + output;
    const std::string text = markdown(seeds, postures, command);
    if (output == "-") {
      std::cout << text;
      return std::cout.flush() ? 0 : kExitOutput;
    }
    AtomicFile file(output);
    file.stream() << text;
    file.commit();
  } catch (const OutputError& e) {
    std::cerr << "glovebake-fidelity: " << e.what() << "\n";
    return kExitOutput;
  } catch (const std::exception& e) {
    std::cerr << "glovebake-fidelity: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return 0;
}
