#include "evaluation/table1.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <sstream>
#include <utility>

#include "evaluation/dense_error.h"
#include "posing/example_transforms.h"
#include "samples/sample_random.h"

namespace glovebake {
namespace {

// Streams of their own, apart from the generator's (sample_hand.cpp uses 1..6 and 100..116).
constexpr std::uint64_t kSelectionStream = 200;
constexpr std::uint64_t kDenseStream = 201;
constexpr std::size_t kSubsetSize = 8;

// A seeded permutation of 0..count-1 (Fisher-Yates with the generator's portable variates).
std::vector<std::size_t> permutation(std::size_t count, std::uint64_t seed) {
  std::vector<std::size_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  auto rng = sample_random::stream(seed, kSelectionStream);
  for (std::size_t i = count; i > 1; --i) {
    const auto j = static_cast<std::size_t>(sample_random::uniform_index(rng, static_cast<int>(i)));
    std::swap(order[i - 1], order[j]);
  }
  return order;
}

std::string fixed(double v, int digits = 2) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

std::string paper_number(double v) {
  char text[48];
  std::snprintf(text, sizeof text, "%#.3g", v);  // as printed in the paper: 8.87, 18.2, 30.0
  return text;
}

std::string names_of(const Table1Report& report, const std::vector<std::size_t>& indices) {
  std::string out;
  for (std::size_t k : indices) {
    if (!out.empty()) out += ", ";
    out += "`" + report.example_names[k] + "`";
    if (report.negative[k]) out += " (negative)";
  }
  return out;
}

const char* paper_method(int m) {
  static const char* const kNames[] = {"1a", "1b", "2"};
  return kNames[m];
}

}  // namespace

PaperTable1Cell paper_table1(int configuration, int method) {
  assert(configuration >= 0 && configuration < 3 && method >= 0 && method < 3);
  // 表 1 マーカ位置の実測値と生成値の平均誤差 (mm): [configuration][method].
  static const PaperTable1Cell kTable[3][3] = {
      {{8.87, 8.40, 28.3}, {7.71, 6.91, 21.8}, {18.2, 15.4, 38.9}},  // (a) 8 random
      {{8.88, 8.00, 22.2}, {7.15, 6.68, 15.1}, {6.69, 5.87, 15.1}},  // (b) negatives removed
      {{8.88, 8.05, 30.0}, {7.90, 6.94, 20.2}, {7.03, 5.98, 18.1}},  // (c) all 16
  };
  return kTable[configuration][method];
}

std::vector<std::size_t> negative_segments(const Table1Report& report) {
  std::vector<std::size_t> out;
  for (std::size_t n = 0; n < report.segment_names.size(); ++n) {
    const std::string& name = report.segment_names[n];
    for (const std::string& finger : report.negative_finger) {
      if (!finger.empty() && name.starts_with(finger + "_")) {
        out.push_back(n);
        break;
      }
    }
  }
  return out;
}

double mean_over_segments(const Table1Configuration& configuration, std::size_t method,
                          const std::vector<std::size_t>& segments) {
  assert(method < configuration.dense_segment_mean_mm.size());
  if (segments.empty()) return std::nan("");
  double sum = 0.0;
  for (std::size_t n : segments) sum += configuration.dense_segment_mean_mm[method][n];
  return sum / double(segments.size());
}

Table1Report compute_table1(const SampleHand& hand, const Table1Options& options) {
  assert(options.dense_postures > 0);
  const HandRig& rig = hand.rig();
  const std::vector<SampleExample>& examples = hand.examples();

  Table1Report report;
  report.sample = hand.options();
  report.options = options;
  report.methods = {CompletionMethod::idw1, CompletionMethod::idw2, CompletionMethod::linear};
  report.evaluation_name = hand.evaluation().example.name;
  for (const Segment& s : rig.segments) report.segment_names.push_back(s.name);
  for (const SampleExample& e : examples) {
    report.example_names.push_back(e.example.name);
    report.negative.push_back(e.negative);
    report.negative_finger.push_back(e.negative ? e.negative_finger : std::string());
    report.negative_note.push_back(e.negative ? e.negative_finger + " finger, MCP " +
                                                    fixed(e.negative_mcp_deg, 1) + "°, PIP " +
                                                    fixed(e.negative_pip_deg, 1) + "°"
                                              : std::string());
  }

  const std::vector<std::size_t> order = permutation(examples.size(), options.seed);
  std::vector<std::size_t> random8(order.begin(),
                                   order.begin() + std::min(kSubsetSize, order.size()));
  std::vector<std::size_t> positive8, all, positives;
  for (std::size_t k : order) {
    if (!examples[k].negative && positive8.size() < kSubsetSize) positive8.push_back(k);
  }
  for (std::size_t k = 0; k < examples.size(); ++k) {
    all.push_back(k);
    if (!examples[k].negative) positives.push_back(k);
  }
  std::sort(random8.begin(), random8.end());
  std::sort(positive8.begin(), positive8.end());

  const auto add = [&](std::string key, std::string label, bool in_paper,
                       std::vector<std::size_t> indices) {
    Table1Configuration config;
    config.key = std::move(key);
    config.label = std::move(label);
    config.in_paper = in_paper;
    config.examples = std::move(indices);
    report.configurations.push_back(std::move(config));
  };
  add("a", "8 random examples", true, random8);
  add("b", "8 examples, negatives removed", true, positive8);
  add("c", "all " + std::to_string(all.size()) + " examples", true, all);
  add("d", "all " + std::to_string(positives.size()) + " positive examples", false, positives);

  const std::vector<DensePosture> postures =
      dense_postures(hand, options.dense_postures, options.seed, kDenseStream);
  const PostureExample held_out[] = {hand.evaluation().example};
  EvaluateOptions evaluate_options;
  evaluate_options.methods = report.methods;
  evaluate_options.registration = options.registration;

  for (Table1Configuration& config : report.configurations) {
    std::vector<PostureExample> used;
    for (std::size_t k : config.examples) used.push_back(examples[k].example);
    config.held_out = evaluate(rig, used, held_out, evaluate_options);
    const std::vector<SegmentExamples> tables = example_transforms(rig, used, options.registration);
    for (CompletionMethod method : report.methods) {
      DenseError dense = dense_error(rig, build_completion_model(rig, tables, method), postures);
      config.dense.push_back(dense.all);
      config.dense_segment_mean_mm.push_back(std::move(dense.segment_mean_mm));
    }
  }
  return report;
}

std::string format_table1_markdown(const Table1Report& report, std::string_view command) {
  std::ostringstream out;
  const std::size_t method_count = report.methods.size();
  out << "# Table 1 on the sample hand\n\n"
      << "Generated by `glovebake-table1` (samples/reproduce_table1.cpp); do not edit by hand.\n"
      << "Regenerate from the repository root with\n\n"
      << "```sh\n"
      << command << "\n```\n\n"
      << "(`glovebake-table1` is the CMake target of that name; the binary is "
         "`<build>/samples/glovebake-table1`.)\n\n"
      << "Sample hand: seed " << report.sample.seed << ", reproduction error "
      << fixed(report.sample.reproduction_error_deg, 1) << "° sd per joint, marker noise "
      << fixed(report.sample.marker_noise_mm, 1) << " mm, glove noise "
      << fixed(report.sample.glove_noise_counts, 1) << " counts, tremor "
      << fixed(report.sample.tremor_deg, 1) << "°, " << report.sample.negative_examples
      << " negative examples (one finger's MCP and PIP off by "
      << fixed(report.sample.negative_min_deg, 0) << "-" << fixed(report.sample.negative_max_deg, 0)
      << "°). Selection and dense-posture seed " << report.options.seed << ", "
      << report.options.dense_postures << " dense postures. "
      << "Method `idw1` = the paper's method 1a, `idw2` = 1b, `linear` = 2.\n\n"
      << "**The paper's numbers are theirs, on a real hand with their capture; ours are on the "
         "synthetic sample hand.** They show the same experiment, not the same data: compare "
         "trends, not values.\n\n";

  out << "## Examples\n\n"
      << "The 16 examples in examples.json order; negatives (ground truth of the sample): ";
  std::vector<std::size_t> negatives;
  for (std::size_t k = 0; k < report.negative.size(); ++k) {
    if (report.negative[k]) negatives.push_back(k);
  }
  if (negatives.empty()) out << "none";
  for (std::size_t i = 0; i < negatives.size(); ++i) {
    out << (i ? "; " : "") << "`" << report.example_names[negatives[i]] << "` ("
        << report.negative_note[negatives[i]] << " in the marker session)";
  }
  out << ".\n\n";
  for (const Table1Configuration& c : report.configurations) {
    out << "- (" << c.key << ") " << c.label << (c.in_paper ? "" : " *(not in the paper)*") << ": "
        << names_of(report, c.examples) << "\n";
  }
  out << "\n(a) is the first 8 of a seeded random permutation of the 16 examples; (b) is the "
         "first 8 positives of the same permutation, so it is (a) with each negative replaced "
         "by the next positive drawn. (d) shows the effect of the negatives at almost equal "
         "example count.\n\n";

  out << "## Held-out evaluation posture (the paper's Table 1)\n\n"
      << "`posing::evaluate`: examples fitted, the evaluation posture `" << report.evaluation_name
      << "` predicted from its glove vector, the forearm placed by registering its reference "
         "markers onto the measured ones; error = |posed − measured| over all "
      << (report.configurations.empty() || report.configurations[0].held_out.empty()
              ? 0
              : report.configurations[0].held_out[0].error.count)
      << " markers of that one capture (which carries its own reproduction error and marker "
         "noise, like the paper's).\n\n";
  out << "| error (mm) | | ours idw1 | ours idw2 | ours linear | paper 1a | paper 1b | paper 2 |\n"
      << "|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (std::size_t ci = 0; ci < report.configurations.size(); ++ci) {
    const Table1Configuration& c = report.configurations[ci];
    const char* stats[] = {"mean", "median", "max"};
    for (int s = 0; s < 3; ++s) {
      out << "| " << (s == 0 ? "(" + c.key + ") " + c.label : std::string()) << " | " << stats[s];
      for (std::size_t m = 0; m < method_count; ++m) {
        const MethodEvaluation& e = c.held_out[m];
        const double v = s == 0 ? e.error.mean_mm : s == 1 ? e.error.median_mm : e.error.max_mm;
        out << " | " << fixed(v);
      }
      for (int m = 0; m < 3; ++m) {
        if (!c.in_paper) {
          out << " | –";
          continue;
        }
        const PaperTable1Cell p = paper_table1(static_cast<int>(ci), m);
        out << " | " << paper_number(s == 0 ? p.mean_mm : s == 1 ? p.median_mm : p.max_mm);
      }
      out << " |\n";
    }
  }

  out << "\n## Dense ground truth (the honest accuracy figure)\n\n"
      << report.options.dense_postures
      << " random postures (`SampleHand::random_posture`, inside the examples' range), each "
         "read once by the simulated glove (`glove_counts`: noise, 8-bit quantisation), posed "
         "with `pose_frame` with the forearm at the identity, and every posed marker compared "
         "with the noise-free true marker (`true_markers_mm`): no capture noise and no "
         "reproduction error on the reference side, many postures instead of one. p95 is the "
         "nearest-rank 95th percentile.\n\n";
  out << "| error (mm) | method | mean | median | p95 | max | markers |\n"
      << "|---|---|---:|---:|---:|---:|---:|\n";
  for (const Table1Configuration& c : report.configurations) {
    for (std::size_t m = 0; m < method_count; ++m) {
      const ErrorSummary& d = c.dense[m];
      out << "| " << (m == 0 ? "(" + c.key + ") " + c.label : std::string()) << " | "
          << method_name(report.methods[m]) << " (" << paper_method(static_cast<int>(m)) << ") | "
          << fixed(d.mean_mm) << " | " << fixed(d.median_mm) << " | " << fixed(d.p95_mm) << " | "
          << fixed(d.max_mm) << " | " << d.count << " |\n";
    }
  }
  // Per segment for (c): where the error comes from (a segment inherits its parents' error).
  for (const Table1Configuration& c : report.configurations) {
    if (c.key != "c") continue;
    out << "\n### Per segment, (" << c.key << ") " << c.label << "\n\n"
        << "Mean marker error (mm) of each segment's markers; a segment carries the error of "
           "the segments between it and the forearm.\n\n"
        << "| segment | held-out idw1 | held-out idw2 | held-out linear | dense idw1 | dense idw2 "
           "| dense linear |\n"
        << "|---|---:|---:|---:|---:|---:|---:|\n";
    for (std::size_t n = 0; n < report.segment_names.size(); ++n) {
      out << "| " << report.segment_names[n];
      for (std::size_t m = 0; m < method_count; ++m)
        out << " | " << fixed(c.held_out[m].segment_mean_mm[n]);
      for (std::size_t m = 0; m < method_count; ++m)
        out << " | " << fixed(c.dense_segment_mean_mm[m][n]);
      out << " |\n";
    }
  }

  const std::vector<std::size_t> affected = negative_segments(report);
  if (!affected.empty()) {
    std::vector<std::size_t> others;
    for (std::size_t n = 0; n < report.segment_names.size(); ++n) {
      if (!std::binary_search(affected.begin(), affected.end(), n)) others.push_back(n);
    }
    std::string affected_names;
    for (std::size_t n : affected) {
      affected_names += (affected_names.empty() ? "" : ", ") + report.segment_names[n];
    }
    out << "\n### Where the negatives act\n\n"
        << "A negative example is wrong only for the fingers grasped differently ("
        << affected_names
        << "); for the other segments it is as good as any. Dense mean error (mm) over those "
           "segments' markers and over all other markers (the forearm and palm included, so "
           "compare down a column, not across):\n\n"
        << "| configuration | method | negative fingers | other segments |\n"
        << "|---|---|---:|---:|\n";
    for (const Table1Configuration& c : report.configurations) {
      for (std::size_t m = 0; m < method_count; ++m) {
        out << "| " << (m == 0 ? "(" + c.key + ") " + c.label : std::string()) << " | "
            << method_name(report.methods[m]) << " | " << fixed(mean_over_segments(c, m, affected))
            << " | " << fixed(mean_over_segments(c, m, others)) << " |\n";
      }
    }
  }
  out << "\nPaper: 表 1 (Table 1) of posture-example-completion, sec. 5.2: the mean, median "
         "and maximum over all markers of their one evaluation grasp, 8 random / 8 with the "
         "negatives removed by hand / all 16 examples.\n";
  return out.str();
}

}  // namespace glovebake
