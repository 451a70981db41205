// glovebake rig: hand.json from the standard template, the reference markers and the meshes
// (bake/build_rig.h).

#include <filesystem>
#include <iomanip>
#include <iostream>

#include "bake/build_rig.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "core/errors.h"

namespace glovebake::cli {
namespace {

int run_rig(Args& args) {
  auto out = args.option("--output", "-o");
  auto markers = args.option("--markers");
  auto meshes = args.option("--meshes");
  auto side = args.option("--template");
  auto sensors = args.option("--sensors");
  auto units = args.option("--mesh-units");
  auto marker_map = args.option("--marker-map");
  auto rest = args.positionals();
  args.finish();
  if (!rest.empty()) throw UsageError("unexpected argument '" + rest[0] + "'");
  if (!markers) throw UsageError("missing --markers REFERENCE (the open-hand capture)");
  if (!meshes) throw UsageError("missing --meshes DIR (one mesh per segment)");
  if (!out) throw UsageError("missing -o HAND.json");
  require_extension(*out, {".json"});
  RigRequest request;
  request.reference_markers = *markers;
  request.meshes_dir = *meshes;
  request.side = template_side_option(side);
  if (units && *units == "m") {
    request.mesh_units_to_mm = 1000.0;
  } else if (units && *units != "mm") {
    throw UsageError("--mesh-units expects mm or m (what hand.json's units can say), got '" +
                     *units + "'");
  }
  if (sensors) request.sensor_map = *sensors;
  if (marker_map) request.marker_map = *marker_map;
  std::vector<std::filesystem::path> inputs = {request.reference_markers};
  if (sensors) inputs.push_back(*sensors);
  if (marker_map) inputs.push_back(*marker_map);
  check_output(*out, inputs);

  const RigResult result = build_rig(request);
  const HandRig& rig = result.rig;
  std::cout << rig.name << " from the template: " << rig.segments.size() << " segments, "
            << rig.sensors.size() << " sensors\n";
  for (std::size_t i = 0; i < rig.segments.size(); ++i) {
    const Segment& s = rig.segments[i];
    const RigSegmentReport& r = result.segments[i];
    std::cout << "  " << std::left << std::setw(12) << s.name << " parent " << std::setw(12)
              << (s.parent < 0 ? "-" : rig.segments[std::size_t(s.parent)].name) << " sensor "
              << std::setw(17) << (s.sensor < 0 ? "-" : rig.sensors[std::size_t(s.sensor)])
              << std::right << " markers " << r.markers.size();
    if (!r.mesh.empty()) {
      std::cout << ", mesh " << r.mesh.filename().string() << " (" << r.mesh_check.triangles
                << " triangles, " << (r.mesh_check.closed ? "closed" : "open")
                << (r.mesh_check.outward ? ", outward" : "") << ")";
      if (!r.farthest_marker.empty())
        std::cout << ", markers within " << std::fixed << std::setprecision(1)
                  << r.farthest_marker_mm << " mm of it" << std::defaultfloat;
    }
    std::cout << "\n";
  }
  for (const std::string& w : result.warnings) std::cerr << "glovebake: warning: " << w << "\n";
  if (!result.problems.empty()) {
    print_problems(result.problems);
    throw InputError(*out, "",
                     "not written: " + std::to_string(result.problems.size()) +
                         (result.problems.size() == 1 ? " problem" : " problems") + " (above)");
  }
  write_rig(*out, request, result);
  std::cout << "wrote " << *out << ": " << rig.segments.size() << " segments, "
            << rig.marker_names.size() << " markers, " << rig.sensors.size() << " sensors\n";
  return 0;
}

}  // namespace

const Command kRigCommand = {
    "rig", "build hand.json from the 18-segment template, reference markers and meshes",
    "usage: glovebake rig --markers REFERENCE.trc --meshes DIR -o HAND.json\n"
    "                     [--template right|left] [--sensors MAP.json] [--marker-map MAP.json]\n"
    "                     [--mesh-units mm|m]\n\n"
    "Builds the rig from the standard 18-segment template (the sample hand's tree and driving\n"
    "sensors: docs/your-own-hand.md): each segment's markers are the reference capture's\n"
    "labels <segment>_1, <segment>_2, <segment>_3 (more allowed; or a marker set's own labels\n"
    "through --marker-map), its mesh DIR/<segment>.ply\n"
    "(or .obj, .stl, .off). Checks what inspect checks (the rig as read_hand reads it, every\n"
    "mesh with CGAL), that markers lie on their meshes and that the hand is the template's\n"
    "side; names every missing marker and mesh with the name expected, and writes nothing then.\n\n"
    "options:\n"
    "  -o, --output FILE  the rig to write (.json); its paths are relative to its folder\n"
    "  --markers FILE  the reference capture (open hand, pose 0): TRC, CSV or C3D\n"
    "  --meshes DIR    the segment meshes, scanned in the same pose and frame\n"
    "  --template T    right (default) or left (the mirror image: same names, tree, sensors)\n"
    "  --sensors FILE  a sensor map (glovebake-sensors/1, docs/formats.md): the template's\n"
    "                  sensor names → the glove's\n"
    "  --marker-map FILE  a marker map (glovebake-markers/1, docs/formats.md): the template's\n"
    "                  marker names → the capture's labels (the rig keeps the capture's)\n"
    "  --mesh-units U  the meshes' unit: mm (default) or m\n\n"
    "example: glovebake rig --markers reference.trc --meshes meshes -o hand.json\n",
    run_rig};

}  // namespace glovebake::cli
