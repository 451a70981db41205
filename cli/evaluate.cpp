#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "importers/read_hand.h"
#include "posing/evaluate.h"

namespace glovebake::cli {
namespace {

using nlohmann::ordered_json;

ordered_json number_or_null(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(); }

void print_table(const HandRig& rig, const std::vector<MethodEvaluation>& results, std::ostream& out) {
  out << std::fixed << std::setprecision(2);
  out << "error (mm)        ";
  for (const auto& r : results) out << std::setw(10) << method_name(r.method);
  out << "\n";
  const auto row = [&](const char* label, auto get) {
    out << std::left << std::setw(18) << label << std::right;
    for (const auto& r : results) out << std::setw(10) << get(r);
    out << "\n";
  };
  row("mean", [](const MethodEvaluation& r) { return r.mean_mm; });
  row("median", [](const MethodEvaluation& r) { return r.median_mm; });
  row("max", [](const MethodEvaluation& r) { return r.max_mm; });
  out << "\nper segment (mean mm)\n";
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    out << "  " << std::left << std::setw(16) << rig.segments[n].name << std::right;
    for (const auto& r : results) out << std::setw(10) << r.segment_mean_mm[n];
    out << "\n";
  }
}

int run_evaluate(Args& args) {
  auto holdout = args.options("--holdout");
  auto use = args.options("--use");
  auto exclude = args.options("--exclude");
  auto method_names = args.options("--methods");
  auto json_path = args.option("--json");
  const bool loo = args.flag("--loo");
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected HAND.json EXAMPLES.json");
  if (holdout.empty() == !loo) throw UsageError("give either --holdout NAME... or --loo");

  EvaluateOptions options;
  if (!method_names.empty()) {
    options.methods.clear();
    for (const auto& name : method_names) options.methods.push_back(parse_method_option(name, CompletionMethod::linear));
  }
  const HandRig rig = read_hand(files[0]);
  const ExampleSet set = read_examples(files[1], rig);

  // Held-out postures are never also used for fitting.
  exclude.insert(exclude.end(), holdout.begin(), holdout.end());
  std::vector<PostureExample> used, held;
  for (std::size_t i : select_examples(set.examples, use, exclude)) used.push_back(set.examples[i]);
  for (const auto& name : holdout) {
    auto it = std::find_if(set.examples.begin(), set.examples.end(), [&](const auto& e) { return e.name == name; });
    if (it == set.examples.end()) throw UsageError("--holdout: no example named '" + name + "'");
    held.push_back(*it);
  }
  const auto results = loo ? evaluate_leave_one_out(rig, used, options) : evaluate(rig, used, held, options);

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
      for (std::size_t n = 0; n < rig.segments.size(); ++n) per_segment[rig.segments[n].name] = number_or_null(r.segment_mean_mm[n]);
      methods[std::string(method_name(r.method))] = {{"mean_mm", r.mean_mm}, {"median_mm", r.median_mm},
                                                      {"max_mm", r.max_mm},  {"markers", r.marker_count},
                                                      {"per_segment_mm", per_segment}};
    }
    ordered_json used_names = ordered_json::array(), held_names = ordered_json::array();
    for (const auto& e : used) used_names.push_back(e.name);
    for (const auto& e : held) held_names.push_back(e.name);
    ordered_json root = {{"methods", methods}, {"used", used_names}, {"holdout", held_names}, {"leave_one_out", loo}};
    AtomicFile file(*json_path);
    file.stream() << root.dump(2) << "\n";
    file.commit();
  }
  return 0;
}

}  // namespace

const Command kEvaluateCommand = {
    "evaluate", "measure completion accuracy on held-out postures (paper Table 1)",
    "usage: glovebake evaluate HAND.json EXAMPLES.json (--holdout NAME... | --loo)\n"
    "                          [--use NAME...] [--exclude NAME...] [--methods idw1,idw2,linear]\n"
    "                          [--json OUT.json]\n\n"
    "Fits on the used examples, completes every held-out posture from its glove vector, places\n"
    "the root by registering the root segment's markers, and compares all predicted markers with\n"
    "the measured ones: mean / median / max error in mm per method, and per segment.\n"
    "  --loo   leave-one-out over the used examples instead of --holdout\n",
    run_evaluate};

}  // namespace glovebake::cli
