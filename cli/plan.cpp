// glovebake plan: which grasps to record next (evaluation/plan_examples.h), as a table, a JSON
// report and a plot.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bake/prepare_take.h"
#include "cli/bake_options.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/json_number.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/grasp_library.h"
#include "evaluation/plan_examples.h"
#include "importers/read_model.h"
#include "plot/write_plot.h"

namespace glovebake::cli {
namespace {

using nlohmann::ordered_json;

// A table cell: "-" where there is no value.
std::string shown(double v, int digits) { return std::isfinite(v) ? fixed(v, digits) : "-"; }

std::string range_text(double lo, double hi) { return shown(lo, 1) + ".." + shown(hi, 1); }

void print_plan(const ExamplePlan& plan, std::ostream& out) {
  out << std::left << std::setw(18) << "sensor" << std::setw(16) << "reach" << std::setw(16)
      << "examples" << std::right << std::setw(9) << "outside" << std::setw(10) << "LOO mm"
      << std::setw(13) << "expected mm"
      << "  " << std::left << std::setw(24) << "widest gap"
      << "wanted\n";
  for (const SensorPlan& s : plan.sensors) {
    const std::string gap = range_text(s.widest_gap.lo, s.widest_gap.hi) + " (" +
                            shown(100.0 * s.widest_gap.frame_fraction, 0) + " %)";
    out << std::left << std::setw(18) << s.name << std::setw(16)
        << range_text(s.reach_min, s.reach_max) << std::setw(16)
        << range_text(s.examples.front(), s.examples.back()) << std::right << std::setw(7)
        << shown(100.0 * s.outside_fraction, 1) << " %" << std::setw(10) << shown(s.loo_mm, 2)
        << std::setw(13) << shown(s.expected_mm, 2) << "  " << std::left << std::setw(24) << gap
        << (s.wanted_gain_mm > 0.0 ? shown(s.wanted, 1) : std::string("-")) << "\n";
  }
  out << std::right;
}

void print_suggestions(const ExamplePlan& plan, std::ostream& out) {
  if (plan.suggestions.empty()) {
    out << "no library grasp lowers the expected error: the examples cover what the "
        << (plan.from_takes ? "takes reach" : "examples span") << "\n";
    return;
  }
  out << "record next (expected error " << shown(plan.expected_mm, 2) << " mm, "
      << shown(plan.expected_after_mm, 2) << " mm with all " << plan.suggestions.size() << "):\n";
  int rank = 0;
  for (const GraspSuggestion& g : plan.suggestions) {
    out << "  " << ++rank << ". " << std::left << std::setw(20) << g.name << std::right << "-"
        << shown(g.gain_mm, 2) << " mm  " << g.object << "\n";
    // The sensors it helps most, with where it should read.
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < g.gains_mm.size(); ++i)
      if (g.gains_mm[i] > 0.0) order.push_back(i);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return g.gains_mm[a] > g.gains_mm[b]; });
    if (order.size() > 4) order.resize(4);
    out << "       ";
    for (std::size_t k = 0; k < order.size(); ++k) {
      const SensorPlan& s = plan.sensors[order[k]];
      out << (k ? ", " : "") << s.name << " near " << shown(g.values[order[k]], 1);
    }
    out << "\n";
  }
}

ordered_json plan_json(const ExamplePlan& plan, const std::string& model_path,
                       const std::vector<std::string>& takes) {
  ordered_json sensors = ordered_json::array();
  for (const SensorPlan& s : plan.sensors) {
    ordered_json segments = ordered_json::array();
    sensors.push_back({{"name", s.name},
                       {"segments", s.segments.size()},
                       {"reach", {s.reach_min, s.reach_max}},
                       {"samples", s.samples},
                       {"examples", s.examples},
                       {"outside_fraction", s.outside_fraction},
                       {"loo_mm", number_or_null(s.loo_mm)},
                       {"rate_inside_mm", s.rate_inside_mm},
                       {"rate_outside_mm", s.rate_outside_mm},
                       {"expected_mm", s.expected_mm},
                       {"widest_gap",
                        {{"from", s.widest_gap.lo},
                         {"to", s.widest_gap.hi},
                         {"frame_fraction", s.widest_gap.frame_fraction}}},
                       {"wanted", s.wanted_gain_mm > 0.0 ? ordered_json(s.wanted) : ordered_json()},
                       {"wanted_gain_mm", s.wanted_gain_mm}});
  }
  ordered_json suggestions = ordered_json::array();
  for (const GraspSuggestion& g : plan.suggestions) {
    ordered_json values = ordered_json::object(), gains = ordered_json::object();
    for (std::size_t i = 0; i < plan.sensors.size(); ++i) {
      values[plan.sensors[i].name] = number_or_null(g.values[i]);
      gains[plan.sensors[i].name] = g.gains_mm[i];
    }
    suggestions.push_back({{"name", g.name},
                           {"object", g.object},
                           {"gain_mm", g.gain_mm},
                           {"values", values},
                           {"gains_mm", gains}});
  }
  return {{"format", "glovebake-plan/1"},
          {"model", model_path},
          {"takes", takes},
          {"reach_from", plan.from_takes ? "takes" : "examples"},
          {"expected_mm", plan.expected_mm},
          {"expected_after_mm", plan.expected_after_mm},
          {"sensors", sensors},
          {"suggestions", suggestions},
          {"recorded", plan.recorded},
          {"unplaced", plan.unplaced}};
}

constexpr PlotColor kErrorColor{0.80f, 0.25f, 0.15f};
constexpr PlotColor kAfterColor{0.20f, 0.45f, 0.75f};
constexpr PlotColor kDensityColor{0.55f, 0.55f, 0.55f};
constexpr PlotColor kExampleColor{0.10f, 0.10f, 0.10f};
constexpr PlotColor kSuggestedColor{0.20f, 0.45f, 0.75f};
constexpr PlotColor kOutsideBand{0.98f, 0.90f, 0.86f};

// One panel per driving sensor: the expected error along its reach now and with the suggestions,
// the takes' density, the examples (dots) and the suggested grasps (rings) on the axis.
Plot plan_plot(const ExamplePlan& plan, const std::string& title) {
  Plot plot;
  plot.title = title;
  const int columns = 4;
  const int rows = (int(plan.sensors.size()) + columns - 1) / columns;
  plot.width_px = 1600;
  plot.height_px = 60 + 300 * std::max(rows, 1);
  for (std::size_t i = 0; i < plan.sensors.size(); ++i) {
    const SensorPlan& s = plan.sensors[i];
    PlotPanel panel;
    const int r = int(i) / columns, c = int(i) % columns;
    panel.frame = {double(c) / columns, double(r) / rows, double(c + 1) / columns,
                   double(r + 1) / rows};
    panel.title = s.name;
    panel.x.label = "glove value";
    panel.y.label = c == 0 ? "expected error (mm)" : "";
    panel.font_px = 11;
    double top = 0.0;
    for (double e : s.error_mm) top = std::max(top, e);
    if (!(top > 0.0)) top = 1.0;
    panel.y.min = -0.08 * top;
    panel.y.max = 1.1 * top;
    if (s.reach_min < s.examples.front())
      panel.bands.push_back({s.reach_min, s.examples.front(), kOutsideBand});
    if (s.reach_max > s.examples.back())
      panel.bands.push_back({s.examples.back(), s.reach_max, kOutsideBand});

    PlotSeries density{i == 0 ? "takes' density (scaled)" : "", s.grid, {}, kDensityColor, 1.2};
    double most = 0.0;
    for (double d : s.density) most = std::max(most, d);
    for (double d : s.density) density.y.push_back(most > 0.0 ? d / most * top : 0.0);
    if (plan.from_takes) panel.series.push_back(std::move(density));

    panel.series.push_back(
        {i == 0 ? "expected error now" : "", s.grid, s.error_mm, kErrorColor, 2.2});

    std::vector<double> added;
    for (const GraspSuggestion& g : plan.suggestions)
      if (std::isfinite(g.values[i])) added.push_back(g.values[i]);
    if (!added.empty()) {
      panel.series.push_back(
          {i == 0 ? "with the suggested grasps" : "", s.grid, s.error_after_mm, kAfterColor, 1.6});
    }
    PlotSeries examples{i == 0 ? "example" : "",
                        s.examples,
                        std::vector<double>(s.examples.size(), 0.0),
                        kExampleColor,
                        0.0,
                        PlotMarker::dot,
                        4.5};
    panel.series.push_back(std::move(examples));
    if (!added.empty()) {
      panel.series.push_back({i == 0 ? "suggested grasp" : "", added,
                              std::vector<double>(added.size(), 0.0), kSuggestedColor, 0.0,
                              PlotMarker::ring, 6.0});
    }
    if (i == 0) panel.legend = PlotLegend::best;
    plot.panels.push_back(std::move(panel));
  }
  return plot;
}

int run_plan(Args& args) {
  auto json_path = args.option("--json");
  auto plot_path = args.option("--plot");
  PlanOptions options;
  options.suggestions = whole_number_option(args.number("--suggest"), "--suggest", "grasps", 0,
                                            int(reference_grasps().size()), options.suggestions);
  const TakeReading reading = read_take_reading(args);
  auto files = args.positionals();
  args.finish();
  if (files.empty()) throw UsageError("expected MODEL.json [TAKE.csv ...]");
  std::vector<std::filesystem::path> inputs(files.begin(), files.end());
  if (json_path) check_output(*json_path, inputs);
  if (plot_path) {
    require_extension(*plot_path, {".png"});
    check_output(*plot_path, inputs);
  }

  const HandModel model = read_model(files[0]);
  const std::vector<std::string> take_paths(files.begin() + 1, files.end());
  std::vector<GloveTake> takes;
  std::size_t frames = 0;
  for (const std::string& path : take_paths) {
    takes.push_back(read_take_for(model, path, reading));
    frames += takes.back().frame_count();
  }
  const ExamplePlan plan = plan_examples(model, takes, options);

  std::cout << "plan for " << files[0] << ": " << model.residuals.size() << " examples, "
            << plan.sensors.size() << " sensors that drive segments; reach "
            << (takes.empty() ? std::string("= the examples' own range (give takes to see how "
                                            "far the glove goes)")
                              : "from " + std::to_string(takes.size()) +
                                    (takes.size() == 1 ? " take (" : " takes (") +
                                    std::to_string(frames) + " frames)")
            << "\n\n";
  print_plan(plan, std::cout);
  std::cout << "expected mm: each sensor's part of the expected error, "
            << shown(plan.expected_mm, 2)
            << " mm: the mean over the segments and the samples of the error expected along each\n"
               "segment's chain from the distance to the nearest example (docs/method.md)\n\n";
  print_suggestions(plan, std::cout);
  if (!plan.recorded.empty()) {
    std::cout << "library grasps already recorded:";
    for (const std::string& name : plan.recorded) std::cout << " " << name;
    std::cout << "\n";
  }
  if (!plan.unplaced.empty()) {
    std::cout << "note: not placed on any sensor (the model's joints never reach their angles):";
    for (const std::string& name : plan.unplaced) std::cout << " " << name;
    std::cout << "\n";
  }
  if (json_path) {
    AtomicFile file(*json_path);
    file.stream() << plan_json(plan, files[0], take_paths).dump(2) << "\n";
    file.commit();
    std::cout << "wrote " << *json_path << "\n";
  }
  if (plot_path) {
    write_plot_png(*plot_path,
                   plan_plot(plan, "Posture examples over the glove's reach: " +
                                       std::filesystem::path(files[0]).filename().string()));
    std::cout << "wrote " << *plot_path << "\n";
  }
  return 0;
}

}  // namespace

const Command kPlanCommand = {
    "plan", "which grasps to record next: the examples against the glove's reach",
    std::string(
        "usage: glovebake plan MODEL.json [TAKE.csv ...] [options]\n\n"
        "For every sensor that drives a segment: the range the takes reach, where the posture\n"
        "examples lie in it, and the error expected from the distance to the nearest example\n"
        "(its rate measured by the model's own leave-one-out errors). Then the library's\n"
        "reference grasps not yet recorded (docs/your-own-hand.md), each placed on every sensor\n"
        "at the value where the model's joint reaches the grasp's typical angle, ranked by how\n"
        "much each would lower that error, one after another. Without takes the reach is the\n"
        "examples' own range, so only the gaps between them count (docs/method.md).\n\n"
        "options:\n"
        "  --suggest N         grasps to recommend (default 5; 0: the table only)\n"
        "  --json FILE         also write the plan as JSON (glovebake-plan/1, docs/formats.md)\n"
        "  --plot FILE.png     a panel per sensor: the expected error over the reach now and with\n"
        "                      the suggested grasps, the takes' density, examples and "
        "suggestions\n") +
        kTakeReadingUsage + "\nexample: glovebake plan model.json takes/*.csv --plot plan.png\n",
    run_plan};

}  // namespace glovebake::cli
