#include "posing/calibrate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/errors.h"

namespace glovebake {
namespace {

bool contains(std::span<const std::string> names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

void check_known(std::span<const PostureExample> examples, std::span<const std::string> names,
                 const char* list) {
  for (const std::string& name : names) {
    const bool known = std::any_of(examples.begin(), examples.end(),
                                   [&](const PostureExample& e) { return e.name == name; });
    if (!known) {
      throw SettingsError("posture example \"" + name + "\" (" + list +
                          ") is not among the examples");
    }
  }
}

}  // namespace

std::vector<std::size_t> select_examples(std::span<const PostureExample> examples,
                                         std::span<const std::string> use,
                                         std::span<const std::string> exclude) {
  check_known(examples, use, "to use");
  check_known(examples, exclude, "to exclude");
  std::vector<std::size_t> chosen;
  for (std::size_t k = 0; k < examples.size(); ++k) {
    const std::string& name = examples[k].name;
    if (!use.empty() && !contains(use, name)) continue;
    if (contains(exclude, name)) continue;
    chosen.push_back(k);
  }
  if (chosen.empty()) throw SettingsError("no posture examples left to calibrate with");
  return chosen;
}

HandModel calibrate(const HandRig& rig, std::span<const PostureExample> examples,
                    const CalibrateOptions& options) {
  const std::vector<std::size_t> chosen = select_examples(examples, options.use, options.exclude);
  std::vector<PostureExample> used;
  used.reserve(chosen.size());
  for (std::size_t k : chosen) used.push_back(examples[k]);

  HandModel model;
  model.rig = rig;
  model.method = options.method;
  model.extrapolation = options.extrapolation;
  model.tables = example_transforms(rig, used, options.registration);
  if (options.reject == RejectMode::automatic) {
    model.rejected = detect_negatives(rig, model.tables, options.detect);
    for (const NegativeFinding& f : model.rejected)
      model.tables[f.segment].examples[f.example].weight = 0.0;
  }
  model.completion =
      build_completion_model(rig, model.tables, options.method, options.extrapolation);

  model.sensor_ranges.resize(rig.sensors.size());
  for (const PostureExample& e : used) {
    for (std::size_t s = 0; s < rig.sensors.size(); ++s) {  // sizes checked by example_transforms
      const double v = e.phi[s];
      if (!std::isfinite(v)) continue;
      SensorRange& range = model.sensor_ranges[s];
      range.min = std::isnan(range.min) ? v : std::min(range.min, v);
      range.max = std::isnan(range.max) ? v : std::max(range.max, v);
    }
  }

  for (std::size_t k = 0; k < used.size(); ++k) {
    ExampleResidual residual;
    residual.name = used[k].name;
    int count = 0;
    for (std::size_t n = 0; n < rig.segments.size(); ++n) {
      if (rig.segments[n].parent < 0) continue;
      const double r = model.tables[n].examples[k].residual_mm;
      residual.mean_mm += r;
      residual.max_mm = std::max(residual.max_mm, r);
      ++count;
    }
    if (count) residual.mean_mm /= count;
    model.residuals.push_back(residual);
  }
  return model;
}

}  // namespace glovebake
