#include <cmath>
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "cli/common.h"
#include "core/errors.h"
#include "importers/model_file.h"
#include "importers/write_markers.h"
#include "posing/pose.h"

namespace glovebake::cli {
namespace {

int run_predict(Args& args) {
  auto out = args.option("--output", "-o");
  auto method = args.option("--method");
  auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected MODEL.json TAKE.csv");
  if (!out) throw UsageError("missing -o OUT.trc|OUT.csv");

  HandModel model = read_model(files[0]);
  if (method) {
    model.method = parse_method_option(method, model.method);
    model.completion = build_completion_model(model.rig, model.tables, model.method);
  }
  GloveTake take = read_take_for(model, files[1]);
  // pose_take names the take in its errors: use the file path so the user can find it.
  take.name = files[1];
  const PoseTrack track = pose_take(model.rig, model.completion, take, 1.0);

  MarkerData markers;
  markers.labels = model.rig.marker_names;
  markers.times_s = take.times_s;
  if (take.frame_count() > 1) markers.rate_hz = double(take.frame_count() - 1) / (take.times_s.back() - take.times_s.front());
  markers.positions_mm.reserve(take.frame_count() * markers.labels.size());
  std::vector<RigidMotion> world(model.rig.segments.size());
  for (std::size_t f = 0; f < track.frame_count(); ++f) {
    for (std::size_t n = 0; n < world.size(); ++n) world[n] = track.at(f, n);
    auto posed = posed_markers(model.rig, world);
    markers.positions_mm.insert(markers.positions_mm.end(), posed.begin(), posed.end());
  }
  write_markers(*out, markers);
  const std::size_t outside = count_out_of_range(model, take);
  std::cout << "wrote " << *out << ": " << track.frame_count() << " frames, " << markers.labels.size()
            << " markers (mm, root at the reference pose), method " << method_name(model.method) << "\n";
  if (outside) {
    std::cout << "warning: " << outside << " frames have sensor values outside the examples' range (extrapolated)\n";
  }
  return 0;
}

}  // namespace

const Command kPredictCommand = {
    "predict", "predict marker positions for every frame of a glove take",
    "usage: glovebake predict MODEL.json TAKE.csv -o OUT.trc|OUT.csv [--method idw1|idw2|linear]\n\n"
    "For every glove frame, completes each segment's transform from the model's examples and\n"
    "moves the reference markers with it (root at the reference pose). Output in millimetres.\n",
    run_predict};

}  // namespace glovebake::cli
