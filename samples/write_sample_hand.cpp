// The sample data set on disk; layout and formats in samples/README.md.

#include <nlohmann/json.hpp>
#include <system_error>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "exporter/write_glove_csv.h"
#include "exporter/write_hand.h"
#include "exporter/write_markers.h"
#include "exporter/write_mesh.h"
#include "samples/fused_scan.h"
#include "samples/sample_hand.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

void make_dir(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw OutputError(dir.string(), "cannot create directory: " + error.message());
}

void write_json(const fs::path& path, const Json& json) {
  AtomicFile file(path);
  file.stream() << json.dump(2) << '\n';
  file.commit();
}

Json posture_json(const HandPosture& posture) {
  Json out = Json::object();
  for (int d = 0; d < kDofCount; ++d) out[std::string(dof_name(d))] = posture.angles_deg[d];
  return out;
}

Json placement_json(const RigidMotion& motion) {
  const Eigen::Quaterniond& q = motion.rotation;
  return {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"translation_mm",
           {motion.translation_mm.x(), motion.translation_mm.y(), motion.translation_mm.z()}}};
}

Json example_entry(const SampleExample& ex, const std::string& folder) {
  const std::string& name = ex.example.name;
  return {{"name", name},
          {"glove", folder + name + ".glove.csv"},
          {"markers", folder + name + ".trc"},
          {"glove_window", {SampleHand::kGloveWindowStart, SampleHand::kGloveWindowEnd}}};
}

Json example_truth(const SampleExample& ex) {
  Json out = {{"name", ex.example.name}, {"negative", ex.negative}};
  if (ex.negative) out["negative_finger"] = ex.negative_finger;
  out["true_phi"] = ex.true_phi;
  out["glove_posture_deg"] = posture_json(ex.glove_posture);
  out["marker_posture_deg"] = posture_json(ex.marker_posture);
  out["placement"] = placement_json(ex.placement);
  return out;
}

Json options_json(const SampleOptions& o) {
  return {{"seed", o.seed},
          {"reproduction_error_deg", o.reproduction_error_deg},
          {"marker_noise_mm", o.marker_noise_mm},
          {"glove_noise_counts", o.glove_noise_counts},
          {"tremor_deg", o.tremor_deg},
          {"negative_examples", o.negative_examples},
          {"negative_min_deg", o.negative_min_deg},
          {"negative_max_deg", o.negative_max_deg},
          {"placement_rotation_deg", o.placement_rotation_deg},
          {"placement_translation_mm", o.placement_translation_mm},
          {"long_take_seconds", o.long_take_seconds},
          {"long_take_rate_hz", o.long_take_rate_hz}};
}

}  // namespace

HandRig write_sample_hand(const fs::path& dir, const SampleHand& hand) {
  const HandRig& rig = hand.rig();
  for (const char* sub : {"meshes", "examples", "eval", "takes", "truth", "roots"})
    make_dir(dir / sub);

  HandRig written = rig;
  for (std::size_t i = 0; i < rig.segments.size(); ++i) {
    const fs::path mesh = dir / "meshes" / (rig.segments[i].name + ".ply");
    write_mesh(mesh, hand.meshes()[i]);
    written.segments[i].mesh_path = mesh.string();
  }
  write_trc(dir / "reference.trc", hand.reference_capture());
  if (hand.options().scan) {
    // The hand as a scanner gives it, for `glovebake segment` (docs/your-own-hand.md, step 3).
    make_dir(dir / "scan");
    const ScannerFiles files = scanner_files(hand, fused_scan(hand));
    write_mesh(dir / "scan" / "hand_scan.ply", files.scan_m);
    write_trc(dir / "scan" / "picked_markers.trc", files.picked);
  }
  // A studio camera for `glovebake render`: 380 mm above the hand at rest, looking down (-Z),
  // the fingers (+Y) to the right of the image, with a little barrel distortion.
  write_json(dir / "camera.json",
             {{"format", "glovebake-camera/1"},
              {"width", 1920},
              {"height", 1080},
              {"fx", 1500.0},
              {"fy", 1500.0},
              {"cx", 959.5},
              {"cy", 539.5},
              {"distortion", {{"k1", -0.05}, {"k2", 0.01}, {"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}}},
              {"world_to_camera",
               {{"rotation", Json::array({Json::array({0, 1, 0}), Json::array({1, 0, 0}),
                                          Json::array({0, 0, -1})})},
                {"translation", {0.0, 22.0, 380.0}},
                {"unit", "mm"}}}});
  {
    AtomicFile file(dir / "hand.json");
    file.stream() << hand_json(written, dir / "reference.trc", dir);
    file.commit();
  }

  Json examples = Json::array();
  for (const SampleExample& ex : hand.examples()) {
    write_glove_csv(dir / "examples" / (ex.example.name + ".glove.csv"), ex.glove);
    write_trc(dir / "examples" / (ex.example.name + ".trc"), ex.markers);
    examples.push_back(example_entry(ex, "examples/"));
  }
  write_json(dir / "examples.json",
             {{"format", "glovebake-examples/1"}, {"hand", "hand.json"}, {"examples", examples}});

  const SampleExample& eval = hand.evaluation();
  write_glove_csv(dir / "eval" / (eval.example.name + ".glove.csv"), eval.glove);
  write_trc(dir / "eval" / (eval.example.name + ".trc"), eval.markers);
  write_json(dir / "eval" / "eval.json", {{"format", "glovebake-examples/1"},
                                          {"hand", "../hand.json"},
                                          {"examples", Json::array({example_entry(eval, "")})}});

  const SampleTake& take = hand.fist_to_open();
  write_glove_csv(dir / "takes" / "fist_to_open.csv", take.glove);
  write_trc(dir / "truth" / "fist_to_open.trc", take.true_markers);
  // World placement: the tracked forearm, and the true markers moved with it.
  write_trc(dir / "roots" / "fist_to_open.trc", hand.forearm_track());
  MarkerData world = take.true_markers;
  for (std::size_t f = 0; f < world.frame_count(); ++f) {
    const RigidMotion forearm = hand.forearm_motion(world.times_s[f]);
    for (std::size_t m = 0; m < world.marker_count(); ++m)
      world.at(f, m) = forearm.apply(world.at(f, m));
  }
  write_trc(dir / "truth" / "fist_to_open_world.trc", world);
  Json takes = Json::array();
  takes.push_back({{"name", "fist_to_open"},
                   {"glove", "takes/fist_to_open.csv"},
                   {"true_markers", "truth/fist_to_open.trc"},
                   {"root",
                    {{"file", "roots/fist_to_open.trc"},
                     {"offset_s", SampleHand::kRootLeadSeconds},
                     {"rate_hz", SampleHand::kRootRateHz},
                     {"true_world_markers", "truth/fist_to_open_world.trc"}}},
                   {"rate_hz", SampleHand::kTakeRateHz},
                   {"frames", take.glove.frame_count()}});
  if (hand.options().long_take_seconds > 0.0) {
    const SampleTake long_take = hand.long_take(hand.options().long_take_seconds);
    const std::string file = "takes/" + long_take.glove.name + ".csv";
    write_glove_csv(dir / file, long_take.glove);
    takes.push_back({{"name", long_take.glove.name},
                     {"glove", file},
                     {"rate_hz", hand.options().long_take_rate_hz},
                     {"frames", long_take.glove.frame_count()}});
  }

  Json curves = Json::array();
  for (std::size_t s = 0; s < rig.sensors.size(); ++s) {
    const SensorCurve& c = hand.sensor_curves()[s];
    curves.push_back({{"sensor", rig.sensors[s]},
                      {"gain", c.gain},
                      {"offset", c.offset},
                      {"saturation_deg", c.saturation_deg},
                      {"curvature", c.curvature}});
  }
  Json negatives = Json::array();
  Json example_truths = Json::array();
  for (const SampleExample& ex : hand.examples()) {
    example_truths.push_back(example_truth(ex));
    if (!ex.negative) continue;
    const std::string& f = ex.negative_finger;
    negatives.push_back({{"name", ex.example.name},
                         {"finger", f},
                         {"segments", {f + "_prox", f + "_mid", f + "_dist"}},
                         {"mcp_offset_deg", ex.negative_mcp_deg},
                         {"pip_offset_deg", ex.negative_pip_deg},
                         {"dip_offset_deg", 2.0 / 3.0 * ex.negative_pip_deg}});
  }
  Json dofs = Json::array();
  for (int d = 0; d < kDofCount; ++d) dofs.push_back(std::string(dof_name(d)));
  write_json(dir / "truth" / "truth.json", {{"format", "glovebake-sample-truth/1"},
                                            {"seed", hand.options().seed},
                                            {"options", options_json(hand.options())},
                                            {"dofs", dofs},
                                            {"sensors", rig.sensors},
                                            {"sensor_curves", curves},
                                            {"reference_phi", hand.true_phi(HandPosture{})},
                                            {"negative_examples", negatives},
                                            {"examples", example_truths},
                                            {"evaluation", example_truth(eval)},
                                            {"takes", takes}});
  return written;
}

HandRig write_sample_hand(const fs::path& dir, const SampleOptions& options) {
  return write_sample_hand(dir, SampleHand(options));
}

}  // namespace glovebake
