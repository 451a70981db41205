#include "cli/bake_options.h"

#include <cmath>
#include <sstream>

#include "cli/common.h"
#include "cli/status_line.h"
#include "importers/read_camera.h"
#include "importers/read_root.h"

namespace glovebake::cli {
namespace {

// "A<sep>B" → two numbers.
std::pair<double, double> parse_pair(const std::string& option, const std::string& text, char sep) {
  const std::size_t at = text.find(sep);
  if (at == std::string::npos) {
    throw UsageError(option + " expects two numbers separated by '" + std::string(1, sep) +
                     "', got '" + text + "'");
  }
  return {parse_number(option, std::string_view(text).substr(0, at)),
          parse_number(option, std::string_view(text).substr(at + 1))};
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
      if (!options.draco) throw UsageError(std::string(name) + " applies with --draco only");
      if (*v < 1 || *v > 30 || *v != std::floor(*v))
        throw UsageError(std::string(name) + " expects 1..30");
      target = int(*v);
      signature << " " << name << " " << target;
    }
  };
  options.embed_buffers = args.flag("--embed-buffers");
  if (options.embed_buffers) signature << " --embed-buffers";
  if (auto camera = args.option("--camera")) {
    options.camera = read_camera(*camera);
    signature << " --camera " << *camera;
  }
  bits("--position-bits", options.position_bits);
  bits("--normal-bits", options.normal_bits);
  bits("--uv-bits", options.uv_bits);
  return options;
}

}  // namespace

// The --root-* settings (the files themselves are inputs: --root, batch's --root-dir).
RootSettings read_root_settings(Args& args, std::ostringstream& signature) {
  RootSettings root;
  root.marker_labels = args.options("--root-markers");
  for (std::size_t i = 0; i < root.marker_labels.size(); ++i)
    signature << (i ? "," : " --root-markers ") << root.marker_labels[i];
  if (auto units = args.option("--root-units")) {
    if (millimetres_per(*units) == 0)
      throw UsageError("--root-units expects mm, cm or m, got '" + *units + "'");
    root.units = *units;
    signature << " --root-units " << *units;
  }
  if (auto rest = args.number("--root-rest")) {
    root.rest_s = *rest;
    signature << " --root-rest " << *rest;
  }
  const auto offset = args.number("--root-offset");
  if (offset) {
    root.timing.offset_s = *offset;
    signature << " --root-offset " << *offset;
  }
  if (auto gap = args.number("--root-max-gap")) {
    if (!(*gap >= 0)) throw UsageError("--root-max-gap expects seconds >= 0");
    root.timing.max_gap_s = *gap;
    signature << " --root-max-gap " << *gap;
  }
  root.timing.hold = args.flag("--root-hold");
  if (root.timing.hold) signature << " --root-hold";
  root.imu_columns = args.options("--root-columns");
  if (!root.imu_columns.empty()) {
    if (root.imu_columns.size() != 4)
      throw UsageError("--root-columns expects four column names: QW,QX,QY,QZ");
    signature << " --root-columns " << root.imu_columns[0] << "," << root.imu_columns[1] << ","
              << root.imu_columns[2] << "," << root.imu_columns[3];
  }
  if (auto sync = args.option("--root-sync")) {
    if (*sync != "auto" && *sync != "off")
      throw UsageError("--root-sync expects auto or off, got '" + *sync + "'");
    root.sync_auto = *sync == "auto";
    if (root.sync_auto && offset)
      throw UsageError("give --root-offset or --root-sync auto, not both");
    signature << " --root-sync " << *sync;
  }
  if (auto transform = args.option("--root-transform")) {
    root.transform = read_transform(*transform);
    signature << " --root-transform " << *transform;
  }
  return root;
}

const char* const kRootFileUsage =
    "world placement (docs/world.md): the root segment follows the tracked forearm\n"
    "  --root FILE       the root's motion: markers (TRC, CSV, C3D; the root segment's markers\n"
    "                    registered each frame) or a rigid-body CSV time,x,y,z,qw,qx,qy,qz;\n"
    "                    repeat it for several takes (one each, in order)\n";

const char* const kRootOptionsUsage =
    "  --root-markers A,B,C  the file's labels of the root segment's markers, in the rig's order\n"
    "  --root-units mm|cm|m  a rigid-body CSV without a '# units:' line\n"
    "  --root-rest S     rigid body: root-file time when the hand held the reference pose\n"
    "  --root-offset S   root-file time = take time + S (default 0)\n"
    "  --root-max-gap S  interpolate over untracked runs up to S seconds (default 0.1)\n"
    "  --root-hold       keep the last tracked pose over longer gaps (reported)\n"
    "  --root-transform FILE.json  the root file's frame to the rig frame\n"
    "                    (glovebake-transform/1; with --root-columns: the IMU's axes)\n"
    "  --root-columns QW,QX,QY,QZ  the take's own IMU quaternion columns: without a root file\n"
    "                    the root (orientation only, aligned at --root-rest S, take time), with\n"
    "                    one the signal --root-sync auto correlates\n"
    "  --root-sync auto  find --root-offset from the forearm's angular speed in both files\n";

const char* const kBakeOptionsUsage =
    "glTF output:\n"
    "  --rig nodes|skin  one node per segment (default) or one skinned mesh with a joint each\n"
    "  --up z|y          the rig's up axis (default z; glTF gets +Y up, metres)\n"
    "  --draco           compress the meshes (KHR_draco_mesh_compression)\n"
    "  --position-bits N with --draco: position quantisation bits, 1..30 (default 14)\n"
    "  --normal-bits N   with --draco: normal quantisation bits, 1..30 (default 10)\n"
    "  --uv-bits N       with --draco: texture coordinate quantisation bits, 1..30 (default 12)\n"
    "  --embed-buffers   .gltf output: the buffer inside the JSON (base64), not OUT.bin beside it\n"
    "  --camera FILE.json  the studio camera (glovebake-camera/1) as a glTF camera node\n"
    "  --tolerance-mm X  keyframe reduction: drop keys while every segment's markers and mesh\n"
    "                    box corners stay within X mm of the full animation at every frame\n"
    "  --no-frame-tables leave out each animation's per-frame glove stream and completion\n"
    "                    spread (docs/formats.md): 0.14 KiB per frame smaller, no spread note,\n"
    "                    no sensor curves in the viewer\n";

const char* const kTakeReadingUsage =
    "reading takes (docs/formats.md, glove take CSV):\n"
    "  --columns FILE.json  the glove's column names → the rig's sensors (glovebake-columns/1)\n"
    "  --time-unit s|ms|us  the unit of the time column (default s; a take whose steps look\n"
    "                    like ms or us is refused until you say which)\n";

const char* const kStreamOptionsUsage =
    "  --fps HZ          key rate (default: each take's own rate: the median step, snapped to\n"
    "                    a common rate within 0.1 %, else 4 digits; takes are resampled)\n"
    "  --method M        completion: auto, coupled, kinematic, linear, idw1, idw2 (default: the "
    "model's)\n"
    "stream stage (docs/animation.md), in this order; repair is on by default: it fills short\n"
    "dropouts, removes one-sample spikes, reports stuck and saturated sensors:\n"
    "  --no-repair       take the samples as they are\n"
    "  --max-gap S       repair: fill dropouts up to S seconds (default 0.1)\n"
    "  --stuck S         repair: report a sensor holding one value longer than S s (default 2,\n"
    "                    0 off)\n"
    "  --adc MIN:MAX     repair: report samples at or beyond these limits as saturated (off)\n"
    "  --rezero T0:T1    re-zero each sensor so its median over T0..T1 (take time, s) matches\n"
    "                    the example held there\n"
    "  --rezero-example NAME  the example --rezero matches (default: the one closest to pose 0)\n"
    "  --trim T0:T1      keep only T0..T1 (take time, s)\n"
    "  --smooth MIN_CUTOFF,BETA  One Euro filter per sensor (Hz, s/count), after resampling\n";

TakeReading read_take_reading(Args& args, std::string* signature) {
  TakeReading reading;
  std::string given;
  if (auto unit = args.option("--time-unit")) {
    if (*unit == "s") {
      reading.time_unit = TimeUnit::s;
    } else if (*unit == "ms") {
      reading.time_unit = TimeUnit::ms;
    } else if (*unit == "us") {
      reading.time_unit = TimeUnit::us;
    } else {
      throw UsageError("--time-unit expects s, ms or us, got '" + *unit + "'");
    }
    given += " --time-unit " + *unit;
  }
  if (auto columns = args.option("--columns")) {
    reading.columns = read_column_map(*columns);
    given += " --columns " + *columns;
  }
  if (signature) *signature += given;
  return reading;
}

GivenBakeOptions read_stream_options(Args& args) {
  GivenBakeOptions given;
  BakeSettings& settings = given.settings;
  std::ostringstream signature;
  std::string reading;
  settings.reading = read_take_reading(args, &reading);
  signature << reading;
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
  settings.root = read_root_settings(args, signature);
  given.roots = args.options("--root");
  given.signature = signature.str();
  return given;
}

GivenBakeOptions read_bake_options(Args& args) {
  GivenBakeOptions given = read_stream_options(args);
  BakeSettings& settings = given.settings;
  std::ostringstream signature;
  signature << given.signature;
  settings.gltf = read_gltf_options(args, signature);
  if (auto tolerance = args.number("--tolerance-mm")) {
    if (!(*tolerance >= 1e-6)) throw UsageError("--tolerance-mm expects a tolerance >= 1e-6 mm");
    settings.tolerance_mm = *tolerance;
    signature << " --tolerance-mm " << *tolerance;
  }
  if (args.flag("--no-frame-tables")) {
    settings.frame_tables = false;
    signature << " --no-frame-tables";
  }
  given.signature = signature.str().empty() ? "" : signature.str().substr(1);
  return given;
}

std::string progress_text(const BakeProgress& p) {
  using Stage = BakeProgress::Stage;
  const std::string counter =
      "take " + std::to_string(p.take) + "/" + std::to_string(p.takes) + ": ";
  switch (p.stage) {
    case Stage::reading:
      return counter + "reading and cleaning " + p.subject;
    case Stage::writing:
      if (p.total == 0) return "writing " + p.subject;
      return progress_bar(p.done, p.total) + " frames posed and written to " + p.subject;
    case Stage::reducing:
      if (p.total == 0) return "reducing keys of " + p.subject;
      return progress_bar(p.done, p.total) + " reducing keys of " + p.subject;
  }
  return {};
}

}  // namespace glovebake::cli
