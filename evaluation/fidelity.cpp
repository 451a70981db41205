#include "evaluation/fidelity.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <utility>

#include "evaluation/point_joint_model.h"
#include "posing/calibrate.h"
#include "posing/detect_negatives.h"
#include "posing/example_transforms.h"
#include "posing/select_completion.h"

namespace glovebake {
namespace {

constexpr std::uint64_t kDenseStream = 301;  // apart from the generator's and table1's streams

std::string fixed(double v, int digits = 2) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

// "kinematic#v" / "coupled#v(sensor+sensor)" / the method name: what auto chose for segment n.
std::string candidate_name(const HandRig& rig, const SegmentModel& s) {
  const CompletionCandidate choice = candidate_of(s);
  std::string c(method_name(choice.method));
  if (choice.variant >= 0) c += "#" + std::to_string(choice.variant);
  if (const CoupledModel* coupled = s.coupled()) {
    c += "(";
    for (int j = 0; j < coupled->inputs; ++j)
      c += (j ? "+" : "") + rig.sensors[std::size_t(coupled->sensor[j])];
    c += ")";
  }
  return c;
}

}  // namespace

std::vector<SampleOptions> fidelity_settings() {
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

FidelitySetting compute_fidelity_setting(const SampleOptions& sample, int dense_postures_count) {
  assert(dense_postures_count >= 1);
  const SampleHand hand(sample);
  const HandRig& rig = hand.rig();
  std::vector<PostureExample> examples;
  std::vector<PostureExample> positives;
  for (const SampleExample& e : hand.examples()) {
    examples.push_back(e.example);
    if (!e.negative) positives.push_back(e.example);
  }
  const std::vector<DensePosture> dense =
      dense_postures(hand, dense_postures_count, sample.seed, kDenseStream);
  FidelitySetting report;
  report.sample = sample;
  for (const Segment& s : rig.segments) report.segment_names.push_back(s.name);

  const auto add = [&](const std::string& label, const CompletionModel& model) {
    DenseError error = dense_error(rig, model, dense);
    report.rows.push_back({label, error.all});
    return error;
  };
  CalibrateOptions options;
  for (CompletionMethod m :
       {CompletionMethod::linear, CompletionMethod::idw1, CompletionMethod::idw2,
        CompletionMethod::markley1, CompletionMethod::markley2, CompletionMethod::kinematic,
        CompletionMethod::coupled, CompletionMethod::automatic}) {
    options.method = m;
    options.reject = RejectMode::none;
    const HandModel model = calibrate(rig, examples, options);
    DenseError error = add(std::string(method_name(m)), model.completion);
    if (m == CompletionMethod::linear) report.linear = std::move(error);
    if (m == CompletionMethod::automatic) {
      report.automatic = std::move(error);
      for (std::size_t n = 1; n < rig.segments.size(); ++n) {
        report.auto_choice.push_back(rig.segments[n].name + " " +
                                     candidate_name(rig, model.completion.segments[n]));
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
      report.negatives.push_back({e.example.name, e.negative_finger});
      for (std::size_t n = 0; n < rig.segments.size(); ++n) {
        if (negative_changes(e.negative_finger, rig.segments[n].name)) truth.push_back({k, int(n)});
      }
    }
    report.true_pairs = truth.size();
    report.flagged = model.rejected.size();
    for (const NegativeFinding& f : model.rejected) {
      const bool hit =
          std::find(truth.begin(), truth.end(), std::pair(f.example, f.segment)) != truth.end();
      report.hits += hit;
      report.findings.push_back({f.example_name, rig.segments[f.segment].name, f.loo_error_mm,
                                 f.rotation_deg, f.threshold_mm, hit});
    }
  }
  options.method = CompletionMethod::linear;
  options.reject = RejectMode::none;
  add("linear, negatives removed by hand", calibrate(rig, positives, options).completion);
  add("point joint (Kirk et al. 2005)", point_joint_model(rig, example_transforms(rig, examples)));
  return report;
}

FidelityReport compute_fidelity(int dense_postures_count,
                                const std::optional<FamilyOptions>& family) {
  FidelityReport report;
  report.dense_postures = dense_postures_count;
  for (const SampleOptions& s : fidelity_settings())
    report.settings.push_back(compute_fidelity_setting(s, dense_postures_count));
  if (family) {
    report.family = *family;
    report.families = compute_families(*family);
  }
  return report;
}

std::string format_fidelity_markdown(const FidelityReport& report, std::string_view command) {
  assert(!report.settings.empty());
  const std::vector<FidelitySetting>& seeds = report.settings;
  std::ostringstream out;
  // The default's (auto --reject auto) worst ratios over the sample settings.
  std::size_t default_row = 0;
  for (std::size_t i = 0; i < seeds[0].rows.size(); ++i)
    if (seeds[0].rows[i].label == "auto --reject auto") default_row = i;
  double default_worst_mean = 0, default_worst_max = 0;
  for (const FidelitySetting& s : seeds) {
    default_worst_mean =
        std::max(default_worst_mean, s.rows[default_row].dense.mean_mm / s.rows[0].dense.mean_mm);
    default_worst_max =
        std::max(default_worst_max, s.rows[default_row].dense.max_mm / s.rows[0].dense.max_mm);
  }
  out << "# Completion fidelity\n\n"
      << "Generated by `glovebake-fidelity` (tools/fidelity_report.cpp); do not edit by hand. "
         "Regenerate from the repository root with\n\n```sh\n"
      << command << "\n```\n\n";
  if (!report.families.empty()) {
    out << format_families_markdown(report.families, report.family, default_worst_mean,
                                    default_worst_max);
  }
  out << "## The sample hand's settings\n\n"
      << "Per sample setting: the 16 examples calibrated with each method (no manual curation "
         "unless the row says so), then "
      << report.dense_postures
      << " random postures (`SampleHand::random_posture`, own random stream), each read once by "
         "the "
         "simulated glove (`glove_counts`), posed with `pose_frame` with the forearm at the "
         "identity, and every posed marker compared with the noise-free `true_markers_mm`. "
         "Errors in mm over all markers of all postures; p95 nearest-rank. Baseline = the "
         "paper's `linear` (method 2) on all 16 examples; ratio = row / baseline.\n\n";
  // Summary over seeds.
  std::vector<std::string> labels;
  for (const FidelityRow& r : seeds[0].rows) labels.push_back(r.label);
  out << "### Summary over settings\n\n"
      << "| method | mean ratio (worst setting) | max ratio (worst setting) |\n|---|---:|---:|\n";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    double worst_mean = 0, worst_max = 0;
    for (const FidelitySetting& s : seeds) {
      worst_mean = std::max(worst_mean, s.rows[i].dense.mean_mm / s.rows[0].dense.mean_mm);
      worst_max = std::max(worst_max, s.rows[i].dense.max_mm / s.rows[0].dense.max_mm);
    }
    out << "| " << labels[i] << " | " << fixed(worst_mean) << " | " << fixed(worst_max) << " |\n";
  }
  const bool goal = default_worst_mean <= 0.5 && default_worst_max <= 0.5;
  out << "\n`glovebake calibrate` uses `auto --reject auto` unless told otherwise (`--method`, "
         "`--reject none`). The goal — mean and max at most 0.5 x the paper's `linear`, with no "
         "manual curation — "
      << (goal ? "holds" : "does not hold") << " for that row in every one of these settings "
      << "(worst " << fixed(default_worst_mean) << " and " << fixed(default_worst_max) << ").\n";
  // Where the error is: per segment, linear vs auto, mean over settings and worst max.
  out << "\n### Where the error is\n\n"
      << "Per segment (world error of its markers, so a segment inherits its parents' errors), "
         "`linear` and `auto` on all 16 examples: the mean over settings of the per-setting mean, "
         "and the largest max of any setting.\n\n"
      << "| segment | linear mean | linear max | auto mean | auto max "
         "|\n|---|---:|---:|---:|---:|\n";
  for (std::size_t n = 1; n < seeds[0].segment_names.size(); ++n) {
    double lm = 0, lx = 0, am = 0, ax = 0;
    for (const FidelitySetting& s : seeds) {
      lm += s.linear.segment_mean_mm[n] / double(seeds.size());
      am += s.automatic.segment_mean_mm[n] / double(seeds.size());
      lx = std::max(lx, s.linear.segment_max_mm[n]);
      ax = std::max(ax, s.automatic.segment_max_mm[n]);
    }
    out << "| " << seeds[0].segment_names[n] << " | " << fixed(lm) << " | " << fixed(lx) << " | "
        << fixed(am) << " | " << fixed(ax) << " |\n";
  }
  out << "\n";
  std::size_t pairs = 0, flagged = 0, hits = 0;
  for (const FidelitySetting& s : seeds)
    pairs += s.true_pairs, flagged += s.flagged, hits += s.hits;
  out << "\nNegative-example detection (`calibrate --reject auto`), all settings: " << hits
      << " of " << flagged << " flagged (example, segment) pairs are true negatives (precision "
      << (flagged ? fixed(double(hits) / double(flagged)) : std::string("–")) << "), " << hits
      << " of " << pairs << " true negative pairs found (recall "
      << (pairs ? fixed(double(hits) / double(pairs)) : std::string("–"))
      << "). A true pair is "
         "a negative example with one of the three segments of the finger it grasped "
         "differently.\n\n";
  for (const FidelitySetting& s : seeds) {
    out << "### Seed " << s.sample.seed << ": reproduction error "
        << fixed(s.sample.reproduction_error_deg, 1) << "°, glove noise "
        << fixed(s.sample.glove_noise_counts, 1) << " counts, " << s.sample.negative_examples
        << " negatives\n\n";
    out << "Negatives (truth): ";
    for (std::size_t i = 0; i < s.negatives.size(); ++i) {
      out << (i ? ", " : "") << "`" << s.negatives[i].example_name << " (" << s.negatives[i].finger
          << ")`";
    }
    if (s.negatives.empty()) out << "none";
    out << ".\n\n| method | mean | median | p95 | max | mean ratio | max ratio |\n"
        << "|---|---:|---:|---:|---:|---:|---:|\n";
    for (const FidelityRow& r : s.rows) {
      out << "| " << r.label << " | " << fixed(r.dense.mean_mm) << " | " << fixed(r.dense.median_mm)
          << " | " << fixed(r.dense.p95_mm) << " | " << fixed(r.dense.max_mm) << " | "
          << fixed(r.dense.mean_mm / s.rows[0].dense.mean_mm) << " | "
          << fixed(r.dense.max_mm / s.rows[0].dense.max_mm) << " |\n";
    }
    out << "\nDetection: " << s.hits << " of " << s.flagged << " flagged pairs true, " << s.hits
        << " of " << s.true_pairs << " true pairs found.";
    if (!s.findings.empty()) out << " Flagged (leave-one-out error / rotation, threshold):";
    out << "\n";
    for (const FidelityFinding& f : s.findings) {
      out << "- `" << f.example_name << "` " << f.segment_name << " " << fixed(f.loo_error_mm, 1)
          << " mm / " << fixed(f.rotation_deg, 1) << "° (> " << fixed(f.threshold_mm, 1) << ")"
          << (f.true_negative ? "" : " **false**") << "\n";
    }
    out << "\n`auto` chose per segment: ";
    for (std::size_t i = 0; i < s.auto_choice.size(); ++i)
      out << (i ? ", " : "") << s.auto_choice[i];
    out << " (`kinematic#v` = kinematic_variants()[v], `coupled#v(sensors)` = "
           "coupled_variants()[v] with "
           "those coupled sensors).\n\n";
  }
  return out.str();
}

}  // namespace glovebake
