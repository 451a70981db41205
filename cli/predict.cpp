#include <cmath>
#include <filesystem>
#include <iostream>

#include "cli/bake_job.h"
#include "cli/commands.h"
#include "core/errors.h"
#include "importers/model_file.h"
#include "importers/write_markers.h"
#include "posing/pose.h"

namespace glovebake::cli {
namespace {

int run_predict(Args& args) {
  auto out = args.option("--output", "-o");
  const BakeSettings settings = read_stream_settings(args);
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected MODEL.json TAKE.csv");
  if (!out) throw UsageError("missing -o OUT.trc|OUT.csv");

  const HandModel model = model_for(read_model(files[0]), settings);
  const PreparedTake prepared = prepare_take(model, files[1], settings);
  const GloveTake& take = prepared.take.uniform;
  const PoseTrack track = pose_take(model.rig, model.completion, take, prepared.take.fps);

  MarkerData markers;
  markers.labels = model.rig.marker_names;
  markers.times_s = take.times_s;
  markers.rate_hz = prepared.take.fps;
  markers.positions_mm.reserve(take.frame_count() * markers.labels.size());
  std::vector<RigidMotion> world(model.rig.segments.size());
  for (std::size_t f = 0; f < track.frame_count(); ++f) {
    for (std::size_t n = 0; n < world.size(); ++n) world[n] = track.at(f, n);
    auto posed = posed_markers(model.rig, world);
    markers.positions_mm.insert(markers.positions_mm.end(), posed.begin(), posed.end());
  }
  write_markers(*out, markers);
  std::cout << "wrote " << *out << ": " << track.frame_count() << " frames at " << prepared.take.fps
            << " Hz, " << markers.labels.size()
            << " markers (mm, root at the reference pose), method " << method_name(model.method)
            << "\n";
  for (const auto& n : prepared.notes) std::cout << "note: " << n << "\n";
  for (const auto& w : prepared.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

}  // namespace

const Command kPredictCommand = {
    "predict", "predict marker positions for every frame of a glove take",
    std::string(
        "usage: glovebake predict MODEL.json TAKE.csv -o OUT.trc|OUT.csv [options]\n\n"
        "Runs the take through the same stream stage as bake (so its frames are bake's keys:\n"
        "times k / fps from 0), completes each segment's transform from the model's examples\n"
        "and moves the reference markers with it (root at the reference pose). Millimetres.\n\n") +
        kStreamOptionsUsage,
    run_predict};

}  // namespace glovebake::cli
