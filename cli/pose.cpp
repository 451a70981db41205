#include "posing/pose.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "animation/repair.h"
#include "bake/bake_takes.h"
#include "bake/pose_hand.h"
#include "bake/prepare_take.h"
#include "cli/bake_options.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/file_name.h"
#include "core/markers.h"
#include "exporter/write_gltf.h"
#include "exporter/write_mesh.h"
#include "importers/read_model.h"

namespace glovebake::cli {
namespace {

/// --glove v1,...,vN: exactly one finite value per model sensor, in the model's sensor order.
std::vector<double> parse_glove(const std::string& text, const HandRig& rig) {
  std::vector<double> phi;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(',', start);
    phi.push_back(parse_number("--glove", std::string_view(text).substr(start, end - start)));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (phi.size() != rig.sensors.size()) {
    std::string names;
    for (const auto& s : rig.sensors) names += (names.empty() ? "" : ",") + s;
    throw UsageError("--glove expects " + std::to_string(rig.sensors.size()) + " values (" + names +
                     "), got " + std::to_string(phi.size()));
  }
  for (std::size_t s = 0; s < phi.size(); ++s) {
    if (std::fabs(phi[s]) > kMaxGloveMagnitude) {
      throw UsageError("--glove value of sensor '" + rig.sensors[s] + "' " + kGloveValueTooLarge);
    }
  }
  return phi;
}

/// --frame TAKE.csv:ROW: row ROW (0-based, over the take's samples) of the take, in the
/// model's sensor order, repaired as bake's stream stage repairs it (dropouts filled, spikes
/// removed) unless `as_written`. A dropout left in a driving sensor is an InputError naming the
/// frame; other sensors are not used, so their dropouts do not matter.
std::vector<double> read_frame(const std::string& spec, const HandModel& model,
                               const TakeReading& reading, bool as_written,
                               std::vector<std::string>& notes, double& time_s) {
  const std::size_t colon = spec.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size()) {
    throw UsageError("--frame expects TAKE.csv:ROW, got '" + spec + "'");
  }
  const std::string path = spec.substr(0, colon);
  const std::string index_text = spec.substr(colon + 1);
  std::size_t index = 0;
  auto [end, error] =
      std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
  if (error != std::errc() || end != index_text.data() + index_text.size()) {
    throw UsageError("--frame row must be a whole number >= 0, got '" + index_text + "'");
  }
  TakeColumns columns;
  GloveTake take = read_take_for(model, path, reading, &columns);
  notes.insert(notes.end(), columns.notes.begin(), columns.notes.end());
  if (index >= take.frame_count()) {
    // A place inside an input file: an input error (exit 3), like any other bad row.
    throw InputError(path, "row " + std::to_string(index),
                     "no such row: the take has " + std::to_string(take.frame_count()) +
                         " rows (0.." + std::to_string(take.frame_count() - 1) + ")");
  }
  std::vector<double> phi(take.sensor_count());
  for (std::size_t s = 0; s < phi.size(); ++s) phi[s] = take.at(index, s);
  time_s = take.times_s[index];
  if (!as_written) {
    take.name = path;  // errors name the file
    repair(take);
    for (const Segment& segment : model.rig.segments) {
      const std::size_t s = std::size_t(std::max(segment.sensor, 0));
      const double repaired = take.at(index, s);
      if (segment.sensor >= 0 && std::isfinite(repaired) && !(repaired == phi[s])) {
        std::ostringstream note;
        note << path << ":frame " << index << ": sensor '" << model.rig.sensors[s] << "' " << phi[s]
             << " repaired to " << repaired << " as bake repairs it (--as-postures: as written)";
        notes.push_back(note.str());
      }
    }
    for (std::size_t s = 0; s < phi.size(); ++s) phi[s] = take.at(index, s);
  }
  for (std::size_t s = 0; s < phi.size(); ++s) {
    if (std::fabs(phi[s]) > kMaxGloveMagnitude) {
      std::ostringstream what;
      what << "sensor '" << model.rig.sensors[s] << "' = " << phi[s] << " " << kGloveValueTooLarge;
      throw InputError(path, "frame " + std::to_string(index), what.str());
    }
  }
  for (const Segment& segment : model.rig.segments) {
    if (segment.sensor >= 0 && !std::isfinite(phi[segment.sensor])) {
      throw InputError(path, "frame " + std::to_string(index),
                       "sensor '" + model.rig.sensors[segment.sensor] + "' (drives segment '" +
                           segment.name + "') is a dropout" +
                           (as_written ? " (--as-postures takes the row as written)"
                                       : " that repair cannot fill (longer than 0.1 s, or at "
                                         "an end of the take)"));
    }
  }
  for (double& v : phi) {
    if (!std::isfinite(v)) v = 0.0;  // drives nothing
  }
  return phi;
}

// OBJ/PLY layout: the rig's mesh units (mm or m, hand.json) and frame unless --mesh-units /
// --mesh-up say otherwise.
MeshLayout mesh_layout(const HandRig& rig, const std::optional<std::string>& units,
                       const std::optional<std::string>& up, GltfOptions::UpAxis rig_up) {
  MeshLayout layout;
  const std::string unit = units ? *units : rig.mesh_units_to_mm == 1000.0 ? "m" : "mm";
  layout.mm_to_units = 1.0 / millimetres_per(unit);
  std::string axes = "the rig frame";
  if (up) {
    const Eigen::Matrix3d to_y_up = rig_to_y_up(rig_up);
    const Eigen::Matrix3d z_up_to_y_up = rig_to_y_up(GltfOptions::UpAxis::z_up);
    layout.axes = *up == "y" ? to_y_up : Eigen::Matrix3d(z_up_to_y_up.transpose() * to_y_up);
    axes = std::string(*up == "y" ? "+Y up" : "+Z up") + " (the rig's +" +
           (rig_up == GltfOptions::UpAxis::z_up ? "Z" : "Y") + ")";
  }
  layout.description = "units " + unit + ", " + axes;
  return layout;
}

int run_pose(Args& args) {
  auto out = args.option("--output", "-o");
  auto glove = args.option("--glove");
  auto frame = args.option("--frame");
  auto method = args.option("--method");
  auto rig_option = args.option("--rig");
  auto up = args.option("--up");
  auto mesh_units = args.option("--mesh-units");
  auto mesh_up = args.option("--mesh-up");
  const bool draco = args.flag("--draco");
  const bool as_postures = args.flag("--as-postures");
  const TakeReading reading = read_take_reading(args);
  const std::vector<std::string> roots = args.options("--root");
  std::ostringstream root_signature;
  const RootSettings root_settings = read_root_settings(args, root_signature);
  auto files = args.positionals();
  args.finish();
  if (files.size() != 1) throw UsageError("expected one MODEL.json");
  if (glove.has_value() == frame.has_value())
    throw UsageError("give exactly one of --glove V1,...,VN or --frame TAKE.csv:ROW");
  if (glove && (as_postures || reading.time_unit || !reading.columns.columns.empty()))
    throw UsageError("--as-postures, --columns and --time-unit apply to --frame TAKE.csv:ROW");
  if (!out) throw UsageError("missing -o OUT.glb|OUT.gltf|OUT.obj|OUT.ply");
  const std::string ext = lower_extension(*out);
  const bool gltf = ext == ".glb" || ext == ".gltf";
  if (!gltf && ext != ".obj" && ext != ".ply")
    throw UsageError("output must end in .glb, .gltf, .obj or .ply");
  const bool placed = !roots.empty() || !root_settings.imu_columns.empty();
  if (roots.size() > 1) throw UsageError("--root: one root file for the one frame");
  if (!placed && !root_signature.str().empty())
    throw UsageError(
        "the --root-* options place --frame's pose: give --root FILE (or --root-columns)");
  if (placed && !frame)
    throw UsageError("--root places --frame TAKE.csv:ROW at that row's time; --glove has none");
  std::vector<std::filesystem::path> inputs = {files[0]};
  if (frame) inputs.emplace_back(frame->substr(0, frame->rfind(':')));
  inputs.insert(inputs.end(), roots.begin(), roots.end());
  check_output(*out, inputs);
  GltfOptions options;
  if (rig_option && *rig_option != "nodes" && *rig_option != "skin") {
    throw UsageError("--rig expects nodes or skin, got '" + *rig_option + "'");
  }
  if (rig_option && *rig_option == "skin") options.rig = GltfOptions::Rig::skin;
  if (up && *up != "z" && *up != "y")
    throw UsageError("--up expects z or y (the rig's up axis), got '" + *up + "'");
  if (up && *up == "y") options.rig_up = GltfOptions::UpAxis::y_up;
  options.draco = draco;
  if (!gltf && (rig_option || draco))
    throw UsageError("--rig and --draco apply to glTF output only");
  if (gltf && (mesh_units || mesh_up))
    throw UsageError("--mesh-units and --mesh-up apply to OBJ/PLY output (glTF is metres, +Y up)");
  if (!gltf && up && !mesh_up)
    throw UsageError("--up (the rig's up axis) applies to OBJ/PLY output with --mesh-up");
  if (mesh_units && *mesh_units != "mm" && *mesh_units != "cm" && *mesh_units != "m")
    throw UsageError("--mesh-units expects mm, cm or m, got '" + *mesh_units + "'");
  if (mesh_up && *mesh_up != "z" && *mesh_up != "y")
    throw UsageError("--mesh-up expects z or y, got '" + *mesh_up + "'");

  HandModel model = read_model(files[0]);
  if (method) {
    model.method = parse_method_option(method, model.method);
    model.completion = build_completion_model(model.rig, model.tables, model.method);
  }
  std::vector<std::string> notes;
  double time_s = 0.0;
  const std::vector<double> phi =
      glove ? parse_glove(*glove, model.rig)
            : read_frame(*frame, model, reading, as_postures, notes, time_s);

  // World placement: the root at the row's time, as bake places that frame.
  RigidMotion root;
  if (placed) {
    PreparedTake one;
    const std::string take_path = frame->substr(0, frame->rfind(':'));
    one.name = std::filesystem::path(take_path).stem().string();
    one.take.uniform.times_s = {time_s};
    place_take(model.rig, take_path, roots.empty() ? std::string() : roots[0], root_settings, one);
    root = one.root_motions.at(0);
    notes.insert(notes.end(), one.notes.begin(), one.notes.end());
    notes.insert(notes.end(), one.warnings.begin(), one.warnings.end());
  }
  std::vector<RigidMotion> world(model.rig.segments.size());
  pose_frame(model.completion, phi, world, root);
  const std::vector<TriangleMesh> meshes = read_meshes(model.rig);

  std::vector<std::string> warnings = out_of_range_warnings(model, phi);
  if (gltf) {
    const GltfSummary summary =
        write_gltf_pose(*out, model.rig, meshes, world, example_pivots_mm(model), options);
    warnings.insert(warnings.end(), summary.warnings.begin(), summary.warnings.end());
    std::cout << "wrote " << *out << ": posed hand, " << model.rig.segments.size() << " segments, "
              << summary.bytes_written << " bytes, no animation\n";
  } else {
    const std::vector<TriangleMesh> posed = posed_meshes(meshes, world);
    std::size_t parts = 0, vertices = 0, triangles = 0;
    for (const TriangleMesh& m : posed) {
      parts += m.vertex_count() > 0;
      vertices += m.vertex_count();
      triangles += m.triangles.size();
    }
    if (triangles == 0)
      throw InputError(files[0], "/segments", "the rig has no segment meshes to pose");
    const MeshLayout layout = mesh_layout(model.rig, mesh_units, mesh_up, options.rig_up);
    std::vector<std::string> names;
    for (const Segment& segment : model.rig.segments) names.push_back(segment.name);
    write_segment_meshes(*out, names, posed, layout);
    std::cout << "wrote " << *out << ": posed hand, " << parts << " segments ("
              << (ext == ".obj" ? "one object each" : "face property 'segment'") << "), "
              << vertices << " vertices, " << triangles << " triangles, " << layout.description
              << "\n";
  }
  for (const auto& n : notes) std::cout << "note: " << n << "\n";
  for (const auto& w : warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

}  // namespace

const Command kPoseCommand = {
    "pose", "write one posed hand (static glTF, or a merged OBJ/PLY mesh)",
    "usage: glovebake pose MODEL.json (--glove V1,...,VN | --frame TAKE.csv:ROW)\n"
    "                      -o OUT.glb|OUT.gltf|OUT.obj|OUT.ply\n"
    "                      [--method auto|coupled|kinematic|linear|idw1|idw2] [--rig nodes|skin] "
    "[--up z|y] [--draco]\n"
    "                      [--mesh-units mm|cm|m] [--mesh-up z|y]\n"
    "                      [--as-postures] [--columns FILE.json] [--time-unit s|ms|us]\n\n"
    "Poses the measured hand for one glove vector (root at the reference pose, or with --frame\n"
    "and --root where the tracked forearm was at that row's time).\n"
    "glTF: the segment tree without animation, each node's own transform being the pose (node\n"
    "origins at the joints, estimated from the model's examples), so Blender shows posed objects\n"
    "(or, with --rig skin, a posed armature) that can be edited further. OBJ/PLY: every segment\n"
    "mesh posed, in one file: OBJ an object (o) and group (g) per segment, PLY one mesh whose\n"
    "faces carry the segment's index (named in the header's comments); by default in the rig\n"
    "frame and the rig's mesh units. For Blender: --mesh-units m --mesh-up y for OBJ (its\n"
    "importer turns +Y up into its +Z up), --mesh-units m --mesh-up z for PLY (read as "
    "written).\n\n"
    "options:\n"
    "  -o, --output FILE  the .glb, .gltf, .obj or .ply to write\n"
    "  --glove V1,...,VN  one value per model sensor, comma separated, in the model's sensor "
    "order\n"
    "  --frame TAKE.csv:ROW  row ROW (0-based, over the take's samples) of a glove take, repaired\n"
    "                     as bake repairs it (a short dropout filled, a one-sample spike removed)\n"
    "  --as-postures      --frame's row as written, without repair\n"
    "  --columns FILE.json  how --frame's take is read: the glove's column names → the rig's\n"
    "  --time-unit s|ms|us  the unit of --frame's time column (default s)\n"
    "  --method M         completion method (default: the model's)\n"
    "  --rig nodes|skin   glTF only: one node per segment (default), or a skinned mesh\n"
    "  --up z|y           the rig's up axis (default z): glTF output, or OBJ/PLY with --mesh-up\n"
    "  --mesh-units mm|cm|m  OBJ/PLY: the unit of the written coordinates (default the rig's)\n"
    "  --mesh-up z|y      OBJ/PLY: the file's up axis, turned from the rig's (default: the rig\n"
    "                     frame as it is)\n"
    "  --draco            glTF only: compress the meshes (KHR_draco_mesh_compression)\n" +
        std::string(kRootFileUsage) + kRootOptionsUsage +
        "\n"
        "example: glovebake pose model.json --frame hand/takes/fist_to_open.csv:240 -o mid.obj\n",
    run_pose};

}  // namespace glovebake::cli
