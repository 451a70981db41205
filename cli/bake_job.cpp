#include "cli/bake_job.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "animation/reduce_keys.h"
#include "cli/common.h"
#include "cli/status_line.h"
#include "core/errors.h"
#include "exporter/estimate_pivots.h"
#include "importers/read_mesh.h"
#include "posing/pose.h"

namespace glovebake::cli {
namespace {

double parse_number(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double v = std::numeric_limits<double>::quiet_NaN();
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v))
    throw UsageError(option + ": '" + text + "' is not a number");
  return v;
}

// "A<sep>B" → two numbers.
std::pair<double, double> parse_pair(const std::string& option, const std::string& text, char sep) {
  const std::size_t at = text.find(sep);
  if (at == std::string::npos) {
    throw UsageError(option + " expects two numbers separated by '" + std::string(1, sep) +
                     "', got '" + text + "'");
  }
  return {parse_number(option, text.substr(0, at)), parse_number(option, text.substr(at + 1))};
}

std::optional<TimeWindow> read_window(Args& args, const std::string& name,
                                      std::ostringstream& signature) {
  const auto text = args.option(name);
  if (!text) return std::nullopt;
  const auto [t0, t1] = parse_pair(name, *text, ':');
  if (t0 > t1) throw UsageError(name + " expects T0:T1 with T0 <= T1, got '" + *text + "'");
  signature << " " << name << " " << *text;
  return TimeWindow{t0, t1};
}

GltfOptions read_gltf_options(Args& args, std::ostringstream& signature) {
  GltfOptions options;
  if (auto rig = args.option("--rig")) {
    if (*rig == "nodes") {
      options.rig = GltfOptions::Rig::nodes;
    } else if (*rig == "skin") {
      options.rig = GltfOptions::Rig::skin;
    } else {
      throw UsageError("--rig expects nodes or skin, got '" + *rig + "'");
    }
    signature << " --rig " << *rig;
  }
  if (auto up = args.option("--up")) {
    if (*up == "z") {
      options.rig_up = GltfOptions::UpAxis::z_up;
    } else if (*up == "y") {
      options.rig_up = GltfOptions::UpAxis::y_up;
    } else {
      throw UsageError("--up expects z or y (the rig's up axis), got '" + *up + "'");
    }
    signature << " --up " << *up;
  }
  options.draco = args.flag("--draco");
  if (options.draco) signature << " --draco";
  const auto bits = [&](const char* name, int& target) {
    if (auto v = args.number(name)) {
      if (*v < 1 || *v > 30 || *v != std::floor(*v))
        throw UsageError(std::string(name) + " expects 1..30");
      target = int(*v);
      signature << " " << name << " " << target;
    }
  };
  bits("--position-bits", options.position_bits);
  bits("--normal-bits", options.normal_bits);
  bits("--uv-bits", options.uv_bits);
  return options;
}

// The glove vector of the example the re-zero window holds: per sensor that drives a segment,
// that example's value; NaN (left as is) for the others.
std::vector<double> rezero_reference(const HandModel& model, const std::optional<std::string>& name,
                                     std::string& chosen) {
  const std::vector<ExampleTransform>& first = model.tables.at(0).examples;
  std::size_t pick = first.size();
  if (name) {
    for (std::size_t k = 0; k < first.size(); ++k) {
      if (first[k].name == *name) pick = k;
    }
    if (pick == first.size())
      throw UsageError("--rezero-example: the model has no example '" + *name + "'");
  } else {
    // Closest to pose 0: the least total rotation of the segments relative to their parents.
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < first.size(); ++k) {
      double total = 0.0;
      for (const SegmentExamples& table : model.tables)
        total += Eigen::AngleAxisd(table.examples[k].q).angle();
      if (total < best) best = total, pick = k;
    }
  }
  chosen = first.at(pick).name;
  std::vector<double> phi(model.rig.sensors.size(), std::numeric_limits<double>::quiet_NaN());
  for (const SegmentExamples& table : model.tables) {
    if (table.sensor >= 0) phi[std::size_t(table.sensor)] = table.examples[pick].phi;
  }
  return phi;
}

std::string seconds_text(double s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << s;
  return out.str();
}

// What repair found, one line per sensor and kind, with up to three time ranges.
void describe(const StreamReport& report, const std::string& take, std::vector<std::string>& notes,
              std::vector<std::string>& warnings) {
  for (const SensorReport& sensor : report.sensors) {
    for (std::size_t i = 0; i < sensor.issues.size();) {
      const StreamIssueKind kind = sensor.issues[i].kind;
      std::size_t end = i;
      std::size_t samples = 0;
      while (end < sensor.issues.size() && sensor.issues[end].kind == kind)
        samples += sensor.issues[end++].count;
      std::ostringstream line;
      line << take << ": sensor '" << sensor.sensor << "': " << issue_name(kind) << " ×"
           << (end - i) << " (" << samples << (samples == 1 ? " sample" : " samples") << ") at ";
      for (std::size_t j = i; j < end && j < i + 3; ++j) {
        const StreamIssue& issue = sensor.issues[j];
        line << (j > i ? ", " : "") << seconds_text(issue.t0_s);
        if (issue.t1_s > issue.t0_s) line << "–" << seconds_text(issue.t1_s);
        line << " s";
      }
      if (end - i > 3) line << ", …";
      const bool repaired =
          kind == StreamIssueKind::dropout_filled || kind == StreamIssueKind::spike;
      (repaired ? notes : warnings).push_back(line.str());
      i = end;
    }
  }
}

}  // namespace

const char* const kBakeOptionsUsage =
    "  --rig nodes|skin  one node per segment (default) or one skinned mesh with a joint each\n"
    "  --up z|y          the rig's up axis (default z; glTF gets +Y up, metres)\n"
    "  --draco           KHR_draco_mesh_compression [--position-bits 14] [--normal-bits 10]\n"
    "                    [--uv-bits 12]\n"
    "  --tolerance-mm X  keyframe reduction: drop keys while every segment's markers and mesh\n"
    "                    box corners stay within X mm of the full animation at every frame\n";

const char* const kStreamOptionsUsage =
    "  --fps HZ          key rate (default: each take's own median rate; takes are resampled)\n"
    "  --method M        completion: auto, coupled, kinematic, linear, idw1, idw2 (default: the "
    "model's)\n"
    "stream stage (docs/animation.md), in this order:\n"
    "  repair            on by default: fills dropouts up to --max-gap S (0.1), removes one-\n"
    "                    sample spikes, reports stuck (--stuck S, 2.0) and saturated sensors\n"
    "                    (--adc MIN:MAX, off); --no-repair takes the samples as they are\n"
    "  --rezero T0:T1    re-zero each sensor so its median over T0..T1 (take time, s) matches\n"
    "                    the example held there: --rezero-example NAME, default the example\n"
    "                    closest to pose 0\n"
    "  --trim T0:T1      keep only T0..T1 (take time, s)\n"
    "  --smooth MIN_CUTOFF,BETA  One Euro filter per sensor (Hz, s/count), after resampling\n";

BakeSettings read_stream_settings(Args& args) {
  BakeSettings settings;
  std::ostringstream signature;
  if (auto fps = args.number("--fps")) {
    if (!(*fps > 0)) throw UsageError("--fps expects a rate > 0");
    settings.stream.fps = *fps;
    signature << " --fps " << *fps;
  }
  if (auto method = args.option("--method")) {
    settings.method = parse_method_option(method, CompletionMethod::automatic);
    signature << " --method " << *method;
  }
  settings.stream.repair = !args.flag("--no-repair");
  if (!settings.stream.repair) signature << " --no-repair";
  RepairOptions& repair = settings.stream.repair_options;
  if (auto gap = args.number("--max-gap")) {
    if (!(*gap >= 0)) throw UsageError("--max-gap expects seconds >= 0");
    repair.max_gap_s = *gap;
    signature << " --max-gap " << *gap;
  }
  if (auto stuck = args.number("--stuck")) {
    repair.stuck_s = *stuck;  // <= 0 disables
    signature << " --stuck " << *stuck;
  }
  if (auto adc = args.option("--adc")) {
    std::tie(repair.adc_min, repair.adc_max) = parse_pair("--adc", *adc, ':');
    if (repair.adc_min >= repair.adc_max) throw UsageError("--adc expects MIN:MAX with MIN < MAX");
    signature << " --adc " << *adc;
  }
  settings.stream.rezero = read_window(args, "--rezero", signature);
  settings.rezero_example = args.option("--rezero-example");
  if (settings.rezero_example) {
    if (!settings.stream.rezero) throw UsageError("--rezero-example needs --rezero T0:T1");
    signature << " --rezero-example " << *settings.rezero_example;
  }
  settings.stream.trim = read_window(args, "--trim", signature);
  if (auto smooth = args.option("--smooth")) {
    const auto [min_cutoff, beta] = parse_pair("--smooth", *smooth, ',');
    if (!(min_cutoff > 0) || !(beta >= 0))
      throw UsageError("--smooth expects MIN_CUTOFF > 0 (Hz) and BETA >= 0");
    settings.stream.smooth = OneEuroOptions{min_cutoff, beta, 1.0};
    signature << " --smooth " << *smooth;
  }
  settings.signature = signature.str();
  return settings;
}

BakeSettings read_bake_settings(Args& args) {
  BakeSettings settings = read_stream_settings(args);
  std::ostringstream signature;
  signature << settings.signature;
  settings.gltf = read_gltf_options(args, signature);
  if (auto tolerance = args.number("--tolerance-mm")) {
    if (!(*tolerance >= 1e-6)) throw UsageError("--tolerance-mm expects a tolerance >= 1e-6 mm");
    settings.tolerance_mm = *tolerance;
    signature << " --tolerance-mm " << *tolerance;
  }
  settings.signature = signature.str().empty() ? "" : signature.str().substr(1);
  return settings;
}

HandModel model_for(HandModel model, const BakeSettings& settings) {
  if (settings.method && *settings.method != model.method) {
    model.method = *settings.method;
    model.completion = build_completion_model(model.rig, model.tables, model.method);
  }
  return model;
}

std::vector<TriangleMesh> read_meshes(const HandRig& rig) {
  std::vector<TriangleMesh> meshes(rig.segments.size());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    if (!rig.segments[n].mesh_path.empty())
      meshes[n] = read_mesh(rig.segments[n].mesh_path, rig.mesh_units_to_mm);
  }
  return meshes;
}

PreparedTake prepare_take(const HandModel& model, const std::string& path,
                          const BakeSettings& settings) {
  PreparedTake out;
  std::vector<double> reference;
  std::string reference_name;
  if (settings.stream.rezero)
    reference = rezero_reference(model, settings.rezero_example, reference_name);
  GloveTake take = read_take_for(model, path, settings.pose_threads);
  out.name = take.name;
  take.name = path;  // errors name the file
  out.take = process_take(std::move(take), settings.stream, reference);
  describe(out.take.report, out.name, out.notes, out.warnings);
  if (!out.take.rezero_offsets.empty()) {
    std::ostringstream line;
    line << out.name << ": re-zeroed to example '" << reference_name << "', offsets (counts)";
    for (std::size_t s = 0; s < out.take.rezero_offsets.size(); ++s) {
      if (out.take.rezero_offsets[s] != 0.0) {
        line << " " << model.rig.sensors[s] << " " << std::showpos << std::setprecision(3)
             << out.take.rezero_offsets[s] << std::noshowpos;
      }
    }
    out.notes.push_back(line.str());
  }
  if (const std::size_t outside = count_out_of_range(model, out.take.uniform)) {
    out.warnings.push_back(
        out.name + ": " + std::to_string(outside) + " of " +
        std::to_string(out.take.uniform.frame_count()) +
        " frames have sensor values outside the examples' range (" +
        std::string(model.extrapolation == Extrapolation::clamp ? "clamped" : "extrapolated") +
        ")");
  }
  return out;
}

namespace {

// A take posed block by block as the exporter reads it.
class PosingReader final : public MotionReader {
 public:
  PosingReader(const HandModel& model, const GloveTake& take)
      : poser_(model.rig, model.completion),
        take_(take),
        rows_(TakePoser::kBlockFrames * model.rig.segments.size()) {}
  std::span<const RigidMotion> read(std::size_t begin) override {
    const std::size_t n = poser_.pose(take_, begin, rows_);
    return std::span<const RigidMotion>(rows_).first(n * (rows_.size() / TakePoser::kBlockFrames));
  }

 private:
  TakePoser poser_;
  const GloveTake& take_;
  std::vector<RigidMotion> rows_;
};

}  // namespace

BakeResult bake_takes(const HandModel& model, const std::vector<TriangleMesh>& meshes,
                      const std::vector<std::string>& takes, const std::filesystem::path& out,
                      const BakeSettings& settings,
                      const std::function<void(const std::string&)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  auto lap_start = start;
  // A plain bake poses each block as the exporter writes it (no track in memory); a reduced
  // one needs the whole track first.
  const bool streamed = settings.tolerance_mm <= 0;
  std::vector<std::pair<std::string, double>> stages;
  if (streamed) {
    stages = {{"read + stream", 0.0}, {"pose + write", 0.0}};
  } else {
    stages = {{"read + stream", 0.0}, {"pose", 0.0}, {"reduce", 0.0}, {"write", 0.0}};
  }
  const auto lap = [&](std::size_t stage) {
    const auto now = std::chrono::steady_clock::now();
    stages[stage].second += std::chrono::duration<double>(now - lap_start).count();
    lap_start = now;
  };
  const auto tell = [&](const std::string& what) {
    if (progress) progress(what);
  };

  BakeResult result;
  std::vector<PreparedTake> prepared(takes.size());
  std::vector<PoseTrack> tracks;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    const std::string& path = takes[i];
    const std::string counter =
        "take " + std::to_string(i + 1) + "/" + std::to_string(takes.size()) + ": ";
    tell(counter + "reading and cleaning " + path);
    prepared[i] = prepare_take(model, path, settings);
    result.notes.insert(result.notes.end(), prepared[i].notes.begin(), prepared[i].notes.end());
    result.warnings.insert(result.warnings.end(), prepared[i].warnings.begin(),
                           prepared[i].warnings.end());
    result.frames += prepared[i].take.uniform.frame_count();
    lap(0);
    if (streamed) continue;
    tell(counter + "posing " + std::to_string(prepared[i].take.uniform.frame_count()) + " frames");
    PoseTrack track = pose_take(model.rig, model.completion, prepared[i].take.uniform,
                                prepared[i].take.fps, {}, settings.pose_threads);
    track.name = prepared[i].name;
    lap(1);
    tracks.push_back(std::move(track));
    // The glove samples are not needed any more.
    prepared[i].take.uniform = GloveTake{};
  }
  result.takes = takes.size();

  GltfOptions gltf = settings.gltf;
  gltf.threads = std::max(1u, settings.pose_threads);
  GltfSummary summary;
  if (streamed) {
    std::vector<TakeStream> streams;
    for (const PreparedTake& take : prepared) {
      const GloveTake& glove = take.take.uniform;
      streams.push_back(TakeStream{take.name, take.take.fps, glove.frame_count(), [&model, &glove] {
                                     return std::make_unique<PosingReader>(model, glove);
                                   }});
    }
    tell("posing and writing " + out.string());
    if (progress) {
      gltf.progress = [&](std::size_t done, std::size_t total) {
        tell(progress_bar(done, total) + " frames posed and written to " + out.string());
      };
    }
    summary = write_gltf_streamed(out, model.rig, meshes, streams, gltf);
    lap(1);
  } else {
    // The reduction must see the node origins the exporter will use.
    if (gltf.pivots_mm.empty()) gltf.pivots_mm = estimate_pivots_mm(model.rig, tracks);
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      tell("reducing keys of " + tracks[t].name);
      const auto reducing = [&](std::size_t done, std::size_t total) {
        tell(progress_bar(done, total) + " reducing keys of " + tracks[t].name);
      };
      const KeyReduction reduction =
          reduce_keys(tracks[t], model.rig, gltf.pivots_mm, settings.tolerance_mm, meshes,
                      progress ? reducing : std::function<void(std::size_t, std::size_t)>{});
      result.keys_full += reduction.keys_before;
      result.max_reduction_error_mm =
          std::max(result.max_reduction_error_mm, reduction.max_error_mm);
      if (reduction.jitter_mm > settings.tolerance_mm) {
        std::ostringstream note;
        note << std::setprecision(2) << tracks[t].name << ": the animation jitters by "
             << reduction.jitter_mm << " mm from frame to frame (median), more than --tolerance-mm "
             << settings.tolerance_mm
             << ", so the keys follow the noise; smoothing first (e.g. --smooth 4,0.01) makes the "
                "file much smaller";
        result.notes.push_back(note.str());
      }
      gltf.key_frames.push_back(reduction.segments);
    }
    lap(2);
    tell("writing " + out.string());
    summary = write_gltf(out, model.rig, meshes, tracks, gltf);
    lap(3);
  }
  result.keys = summary.keys_written;
  if (streamed) result.keys_full = summary.keys_written;
  result.channels = summary.channels_written;
  result.bytes = summary.bytes_written;
  result.warnings.insert(result.warnings.end(), summary.warnings.begin(), summary.warnings.end());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.stage_seconds = stages;
  return result;
}

std::string human_bytes(std::uintmax_t bytes) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  if (bytes >= 1 << 20) {
    s << double(bytes) / double(1 << 20) << " MiB";
  } else {
    s << double(bytes) / 1024.0 << " KiB";
  }
  return s.str();
}

std::string summary_line(const BakeResult& r) {
  std::ostringstream s;
  s << r.takes << (r.takes == 1 ? " take, " : " takes, ") << r.frames << " frames, " << r.keys
    << " keys";
  if (r.keys != r.keys_full) {
    s << " (of " << r.keys_full << ", max " << std::fixed << std::setprecision(3)
      << r.max_reduction_error_mm << " mm off)";
  }
  s << " in " << r.channels << " channels, " << human_bytes(r.bytes) << ", " << std::fixed
    << std::setprecision(2) << r.seconds << " s";
  if (!r.warnings.empty())
    s << ", " << r.warnings.size() << (r.warnings.size() == 1 ? " warning" : " warnings");
  return s.str();
}

}  // namespace glovebake::cli
