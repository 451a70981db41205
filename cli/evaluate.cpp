#include "evaluation/evaluate.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <span>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/json_number.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/file_name.h"
#include "evaluation/completion_curves.h"
#include "importers/read_hand.h"
#include "importers/read_model.h"
#include "plot/write_plot.h"

namespace glovebake::cli {
namespace {

using nlohmann::ordered_json;

void print_table(const HandRig& rig, const std::vector<MethodEvaluation>& results,
                 std::ostream& out) {
  out << std::fixed << std::setprecision(2);
  out << "error (mm)        ";
  for (const auto& r : results) out << std::setw(10) << method_name(r.method);
  out << "\n";
  const auto row = [&](const char* label, auto get) {
    out << std::left << std::setw(18) << label << std::right;
    for (const auto& r : results) out << std::setw(10) << get(r);
    out << "\n";
  };
  row("mean", [](const MethodEvaluation& r) { return r.error.mean_mm; });
  row("median", [](const MethodEvaluation& r) { return r.error.median_mm; });
  row("max", [](const MethodEvaluation& r) { return r.error.max_mm; });
  out << "\nper segment (mean mm)\n";
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    out << "  " << std::left << std::setw(16) << rig.segments[n].name << std::right;
    for (const auto& r : results) out << std::setw(10) << r.segment_mean_mm[n];
    out << "\n";
  }
}

// ---- --plots: the paper's Fig. 12 per segment, and the per-segment errors -----------------

// Okabe-Ito colours (distinguishable with the common colour-vision deficiencies).
PlotColor method_color(CompletionMethod method) {
  switch (method) {
    case CompletionMethod::idw1:
      return {0.902f, 0.624f, 0.0f};  // orange
    case CompletionMethod::idw2:
      return {0.337f, 0.706f, 0.914f};  // sky blue
    case CompletionMethod::linear:
      return {0.0f, 0.620f, 0.451f};  // bluish green
    case CompletionMethod::kinematic:
      return {0.835f, 0.369f, 0.0f};  // vermillion
    case CompletionMethod::automatic:
      return {0.0f, 0.447f, 0.698f};  // blue
    default:
      return {0.55f, 0.40f, 0.75f};  // any later method: violet
  }
}
constexpr PlotColor kExampleColor{0.1f, 0.1f, 0.1f};
constexpr PlotColor kRejectedColor{0.8f, 0.0f, 0.6f};  // magenta cross
constexpr PlotColor kOutsideRange{0.95f, 0.95f, 0.95f};

std::string hex(PlotColor c) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", int(std::lround(c.r * 255)),
                int(std::lround(c.g * 255)), int(std::lround(c.b * 255)));
  return text;
}

// File name part: letters, digits, '-' and '_' kept, anything else '_'.
std::string file_stem(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return out.empty() ? "segment" : out;
}

ordered_json layout_json(const PanelLayout& L) {
  return {{"left", L.left},   {"top", L.top},     {"right", L.right}, {"bottom", L.bottom},
          {"x_min", L.x_min}, {"x_max", L.x_max}, {"y_min", L.y_min}, {"y_max", L.y_max}};
}

struct PlotJob {
  const HandRig& rig;
  std::span<const SegmentCurves> curves;  // completion_curves of the evaluated methods' models
  std::span<const MethodEvaluation> results;
  std::string error_title;
};

// One segment: q0 (large, left) and q1..q3 (small, right) against the driving sensor, a curve
// per method, the examples as dots, rejected ones (weight 0) as crosses.
Plot completion_plot(const PlotJob& job, const SegmentCurves& curves, ordered_json& info) {
  const Segment& segment = job.rig.segments[curves.segment];
  const std::string& sensor = job.rig.sensors[curves.sensor];
  const double x0 = curves.phi_min, x1 = curves.phi_max;
  const std::size_t rejected = curves.rejected;

  Plot plot;
  plot.width_px = 1200;
  plot.height_px = 720;
  plot.title = segment.name + ": completion on " + sensor + "  (" +
               std::to_string(curves.examples.size()) + " examples" +
               (rejected ? ", " + std::to_string(rejected) + " rejected" : std::string()) + ")";
  const std::array<std::string, 4> names{"q0 (w)", "q1 (x)", "q2 (y)", "q3 (z)"};
  for (int c = 0; c < 4; ++c) {
    PlotPanel panel;
    if (c == 0) {
      panel.frame = {0.0, 0.0, 0.64, 1.0};
      panel.y.label = names[0];
      panel.x.label = sensor + " (glove value)";
      panel.legend = PlotLegend::best;
    } else {
      panel.frame = {0.655, (c - 1) / 3.0, 1.0,
                     c / 3.0};  // the small panels' margins keep them apart
      panel.title = names[c];
      panel.font_px = 12;
      if (c == 3) panel.x.label = sensor;
    }
    panel.x.min = x0;
    panel.x.max = x1;
    panel.bands = {{x0, curves.used_min, kOutsideRange}, {curves.used_max, x1, kOutsideRange}};
    plot.panels.push_back(panel);
  }

  // Curves: one series per method and component.
  for (const CompletionCurve& curve : curves.curves) {
    std::string label(method_name(curve.method));
    if (curve.method == CompletionMethod::automatic)
      label += " (chose " + std::string(method_name(curve.segment_method)) + ")";
    for (int c = 0; c < 4; ++c) {
      PlotSeries series;
      series.label = c == 0 ? label : "";
      series.color = method_color(curve.method);
      series.line_width_px = curve.method == CompletionMethod::automatic ? 2.8 : 2.2;
      series.x = curve.phi;
      series.y.reserve(curve.q_wxyz.size());
      for (const std::array<double, 4>& q : curve.q_wxyz) series.y.push_back(q[c]);
      plot.panels[c].series.push_back(std::move(series));
    }
  }

  // Examples on top: used ones as dots, rejected ones as crosses.
  ordered_json examples = ordered_json::array();
  for (int c = 0; c < 4; ++c) {
    PlotSeries used, dropped;
    used.label = c == 0 ? "example" : "";
    used.color = kExampleColor;
    used.marker = PlotMarker::dot;
    used.marker_radius_px = c == 0 ? 5.0 : 3.5;
    dropped.label = c == 0 && rejected ? "rejected example (weight 0)" : "";
    dropped.color = kRejectedColor;
    dropped.marker = PlotMarker::cross;
    dropped.marker_radius_px = c == 0 ? 7.0 : 5.0;
    for (const CurveExample& e : curves.examples) {
      PlotSeries& s = e.rejected ? dropped : used;
      s.x.push_back(e.phi);
      s.y.push_back(e.q_wxyz[c]);
      if (c == 0)
        examples.push_back(
            {{"name", e.name}, {"phi", e.phi}, {"q0", e.q_wxyz[0]}, {"rejected", e.rejected}});
    }
    plot.panels[c].series.push_back(std::move(used));
    if (!dropped.x.empty()) plot.panels[c].series.push_back(std::move(dropped));
  }
  info["segment"] = segment.name;
  info["sensor"] = sensor;
  info["examples"] = examples;
  info["q0_panel"] = layout_json(plot_layout(plot)[0]);
  return plot;
}

Plot error_plot(const PlotJob& job, ordered_json& info) {
  Plot plot;
  PlotPanel panel;
  for (const Segment& s : job.rig.segments) panel.categories.push_back(s.name);
  for (const MethodEvaluation& r : job.results) {
    char mean[64];
    std::snprintf(mean, sizeof mean, " (mean %.2f mm)", r.error.mean_mm);
    panel.bars.push_back(
        {std::string(method_name(r.method)) + mean, method_color(r.method), r.segment_mean_mm});
  }
  panel.x.label = "mean marker error per segment (mm)";
  panel.legend = PlotLegend::best;
  plot.title = job.error_title;
  plot.width_px = 1000;
  const int rows = int(job.results.size()) * 8 + 12;
  plot.height_px = std::max(420, 130 + int(panel.categories.size()) * rows);
  plot.panels.push_back(std::move(panel));
  info["categories"] = plot.panels[0].categories;
  info["panel"] = layout_json(plot_layout(plot)[0]);
  return plot;
}

void write_plots(const std::filesystem::path& dir, const PlotJob& job) {
  ordered_json index = ordered_json::object();
  ordered_json colours = ordered_json::object();
  for (const MethodEvaluation& r : job.results)
    colours[std::string(method_name(r.method))] = hex(method_color(r.method));
  colours["example"] = hex(kExampleColor);
  colours["rejected"] = hex(kRejectedColor);
  index["colors"] = colours;
  ordered_json segments = ordered_json::array();
  std::set<std::string> taken;
  std::size_t written = 0;
  for (const SegmentCurves& curves : job.curves) {
    const std::string& name = job.rig.segments[curves.segment].name;
    std::string stem = "completion_" + file_stem(name);
    for (int k = 2; taken.count(stem); ++k)
      stem = "completion_" + file_stem(name) + "_" + std::to_string(k);
    taken.insert(stem);
    ordered_json info = ordered_json::object();
    const Plot plot = completion_plot(job, curves, info);
    info["file"] = stem + ".png";
    write_plot_png(dir / (stem + ".png"), plot);
    segments.push_back(info);
    ++written;
  }
  index["segments"] = segments;
  ordered_json errors = ordered_json::object();
  errors["file"] = "errors.png";
  const Plot plot = error_plot(job, errors);
  write_plot_png(dir / "errors.png", plot);
  index["errors"] = errors;
  AtomicFile file(dir / "plots.json");
  file.stream() << index.dump(2) << "\n";
  file.commit();
  std::cout << "wrote " << written + 1 << " plots and plots.json to " << dir.string() << "\n";
}

// evaluate MODEL.json POSTURES.json: the model as calibrated, on postures it was not fitted on.
int evaluate_calibrated(const std::string& model_path, const std::string& postures_path,
                        const std::optional<std::string>& json_path) {
  const HandModel model = read_model(model_path);
  const ExampleSet set = read_examples(postures_path, model.rig);
  if (set.examples.empty()) throw InputError(postures_path, "", "no postures to evaluate");
  const MethodEvaluation result = evaluate_model(model.rig, model.completion, set.examples);
  std::size_t rejected = 0;
  for (const SegmentExamples& table : model.tables) {
    for (const ExampleTransform& e : table.examples) rejected += e.weight == 0.0;
  }
  std::cout << "model " << model_path << " as calibrated (method " << method_name(model.method)
            << ", " << model.residuals.size() << " examples, " << rejected
            << " (example, segment) pairs rejected) on " << set.examples.size()
            << (set.examples.size() == 1 ? " posture of " : " postures of ") << postures_path
            << "\n";
  print_table(model.rig, {result}, std::cout);
  if (json_path) {
    ordered_json per_segment = ordered_json::object(), per_posture = ordered_json::object();
    for (std::size_t n = 0; n < model.rig.segments.size(); ++n)
      per_segment[model.rig.segments[n].name] = number_or_null(result.segment_mean_mm[n]);
    for (std::size_t k = 0; k < set.examples.size(); ++k)
      per_posture[set.examples[k].name] = number_or_null(result.posture_mean_mm[k]);
    const ordered_json root = {{"model", model_path},
                               {"method", std::string(method_name(model.method))},
                               {"postures", postures_path},
                               {"mean_mm", result.error.mean_mm},
                               {"median_mm", result.error.median_mm},
                               {"max_mm", result.error.max_mm},
                               {"markers", result.error.count},
                               {"per_segment_mm", per_segment},
                               {"per_posture_mm", per_posture}};
    AtomicFile file(*json_path);
    file.stream() << root.dump(2) << "\n";
    file.commit();
  }
  return 0;
}

int run_evaluate(Args& args) {
  auto holdout = args.options("--holdout");
  auto use = args.options("--use");
  auto exclude = args.options("--exclude");
  auto method_names = args.options("--methods");
  auto json_path = args.option("--json");
  auto plots_dir = args.option("--plots");
  auto reject = args.option("--reject");
  const bool loo = args.flag("--loo");
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2)
    throw UsageError("expected HAND.json EXAMPLES.json, or MODEL.json POSTURES.json");
  if (lower_extension(files[0]) == ".json" && json_format(files[0]) == "glovebake-model/1") {
    // The model is fitted already: nothing chooses what a fit uses.
    for (const auto& [given, name] :
         {std::pair{!holdout.empty(), "--holdout"}, std::pair{loo, "--loo"},
          std::pair{!use.empty(), "--use"}, std::pair{!exclude.empty(), "--exclude"},
          std::pair{!method_names.empty(), "--methods"},
          std::pair{plots_dir.has_value(), "--plots"}, std::pair{reject.has_value(), "--reject"}}) {
      if (given)
        throw UsageError(std::string(name) +
                         " does not apply to a calibrated model (MODEL.json POSTURES.json "
                         "evaluates the model as it is on every posture)");
    }
    return evaluate_calibrated(files[0], files[1], json_path);
  }
  if (holdout.empty() == !loo) throw UsageError("give either --holdout NAME... or --loo");
  RejectMode reject_mode = RejectMode::none;
  if (reject) {
    if (!plots_dir) throw UsageError("--reject applies to --plots only");
    if (*reject == "auto")
      reject_mode = RejectMode::automatic;
    else if (*reject != "none")
      throw UsageError("unknown --reject '" + *reject + "' (none, auto)");
  }
  // Before any work: the folder must exist (it is not created, so a typo writes nothing).
  if (plots_dir && !std::filesystem::is_directory(*plots_dir)) {
    throw OutputError(*plots_dir, "--plots: no such directory");
  }

  EvaluateOptions options;
  if (!method_names.empty()) {
    options.methods.clear();
    for (const auto& name : method_names)
      options.methods.push_back(parse_method_option(name, CompletionMethod::linear));
  }
  const HandRig rig = read_hand(files[0]);
  const ExampleSet set = read_examples(files[1], rig);

  // Held-out postures are never also used for fitting.
  exclude.insert(exclude.end(), holdout.begin(), holdout.end());
  std::vector<PostureExample> used, held;
  for (std::size_t i : select_examples(set.examples, use, exclude)) used.push_back(set.examples[i]);
  for (const auto& name : holdout) {
    auto it = std::find_if(set.examples.begin(), set.examples.end(),
                           [&](const auto& e) { return e.name == name; });
    if (it == set.examples.end()) throw UsageError("--holdout: no example named '" + name + "'");
    held.push_back(*it);
  }
  const auto results =
      loo ? evaluate_leave_one_out(rig, used, options) : evaluate(rig, used, held, options);

  std::cout << (loo ? "leave-one-out over " : "held out: ");
  if (loo) {
    std::cout << used.size() << " examples\n";
  } else {
    for (const auto& h : held) std::cout << h.name << " ";
    std::cout << "(fit on " << used.size() << " examples)\n";
  }
  print_table(rig, results, std::cout);

  if (json_path) {
    ordered_json methods = ordered_json::object();
    for (const auto& r : results) {
      ordered_json per_segment = ordered_json::object();
      for (std::size_t n = 0; n < rig.segments.size(); ++n)
        per_segment[rig.segments[n].name] = number_or_null(r.segment_mean_mm[n]);
      methods[std::string(method_name(r.method))] = {{"mean_mm", r.error.mean_mm},
                                                     {"median_mm", r.error.median_mm},
                                                     {"max_mm", r.error.max_mm},
                                                     {"markers", r.error.count},
                                                     {"per_segment_mm", per_segment}};
    }
    ordered_json used_names = ordered_json::array(), held_names = ordered_json::array();
    for (const auto& e : used) used_names.push_back(e.name);
    for (const auto& e : held) held_names.push_back(e.name);
    ordered_json root = {{"methods", methods},
                         {"used", used_names},
                         {"holdout", held_names},
                         {"leave_one_out", loo}};
    AtomicFile file(*json_path);
    file.stream() << root.dump(2) << "\n";
    file.commit();
  }

  if (plots_dir) {
    // The curves are the models fitted on all used examples (what calibrate would build), with
    // calibrate's rejection when asked; the bars are the errors measured above.
    CalibrateOptions calibrate_options;
    calibrate_options.method = CompletionMethod::linear;
    calibrate_options.reject = reject_mode;
    calibrate_options.registration = options.registration;
    const HandModel fitted = calibrate(rig, used, calibrate_options);
    std::vector<CompletionModel> models;
    for (CompletionMethod method : options.methods)
      models.push_back(build_completion_model(rig, fitted.tables, method));
    std::string title;
    if (loo) {
      title =
          "Leave-one-out marker error per segment (" + std::to_string(used.size()) + " examples)";
    } else {
      title = "Held-out marker error per segment (";
      for (std::size_t h = 0; h < held.size(); ++h) title += (h ? ", " : "") + held[h].name;
      title += "; fit on " + std::to_string(used.size()) + ")";
    }
    const std::vector<SegmentCurves> curves = completion_curves(rig, fitted.tables, models);
    write_plots(*plots_dir, PlotJob{rig, curves, results, title});
  }
  return 0;
}

}  // namespace

const Command kEvaluateCommand = {
    "evaluate", "measure completion accuracy on held-out postures (paper Table 1)",
    "usage: glovebake evaluate HAND.json EXAMPLES.json (--holdout NAME... | --loo)\n"
    "                          [--use NAME...] [--exclude NAME...] [--methods idw1,idw2,linear]\n"
    "                          [--json OUT.json] [--plots DIR [--reject none|auto]]\n"
    "       glovebake evaluate MODEL.json POSTURES.json [--json OUT.json]\n\n"
    "Fits on the used examples, completes every held-out posture from its glove vector, places\n"
    "the root by registering the root segment's markers, and compares all predicted markers with\n"
    "the measured ones: mean / median / max error in mm per method, and per segment.\n"
    "With a calibrated model first, evaluates that model as it is (its per-segment methods and\n"
    "rejected examples, what predict and bake use) on every posture of POSTURES.json (e.g. the\n"
    "sample's eval/eval.json), which should not be among the examples it was fitted on.\n\n"
    "options:\n"
    "  --holdout NAME...  evaluate on these examples (fit on the others)\n"
    "  --loo     leave-one-out over the used examples instead of --holdout\n"
    "  --use NAME...      only these examples\n"
    "  --exclude NAME...  leave these examples out\n"
    "  --methods M,M      the completion methods to compare (default idw1,idw2,linear; any of\n"
    "            idw1, idw2, linear, markley1, markley2, kinematic, coupled, auto)\n"
    "  --json FILE        also write the figures as JSON to FILE\n"
    "  --plots DIR        write PNG plots into the existing folder DIR: per segment its\n"
    "            completion curves (q0..q3 against the driving sensor, one curve per method,\n"
    "            fitted on the used examples; the examples as dots) as completion_<segment>.png,\n"
    "            the per-segment errors as errors.png, and what they show in numbers as "
    "plots.json\n"
    "  --reject R         with --plots: auto fits the curves without the examples calibrate\n"
    "            --reject auto rejects and marks them as crosses (the error figures are\n"
    "            unchanged); none (default) uses every example\n\n"
    "example: glovebake evaluate hand/hand.json hand/examples.json --loo\n",
    run_evaluate};

}  // namespace glovebake::cli
