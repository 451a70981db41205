// glovebake segment: one hand scan into the rig's segment meshes (scan/segment_scan.h).

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bake/build_rig.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/markers.h"
#include "exporter/write_mesh.h"
#include "importers/read_hand.h"
#include "importers/read_markers.h"
#include "importers/read_mesh.h"
#include "scan/segment_scan.h"

namespace glovebake::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

ordered_json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The rig: hand.json as it is (its meshes ignored), or the template over a reference capture.
HandRig rig_for(const std::optional<std::string>& hand, const std::optional<std::string>& markers,
                const std::optional<std::string>& side, const std::optional<std::string>& map) {
  if (hand && markers) throw UsageError("--hand or --markers, not both");
  if (hand) {
    if (side || map) throw UsageError("--template and --marker-map go with --markers, not --hand");
    return read_hand(*hand);
  }
  if (!markers)
    throw UsageError("missing --hand HAND.json or --markers REFERENCE (the open-hand capture)");
  RigRequest request;
  request.reference_markers = *markers;
  request.side = template_side_option(side);
  if (map) request.marker_map = *map;
  RigResult result = build_rig(request);
  if (!result.problems.empty()) {
    print_problems(result.problems);
    throw InputError(*markers, "",
                     "no rig: " + std::to_string(result.problems.size()) +
                         (result.problems.size() == 1 ? " problem" : " problems") + " (above)");
  }
  return std::move(result.rig);
}

// The markers picked on the scan, in the rig's marker order (NaN where not picked).
std::vector<Eigen::Vector3d> picked_markers(const std::string& path, const HandRig& rig) {
  const MarkerData data = read_markers(path);
  const std::vector<Eigen::Vector3d> mean = mean_positions(data);
  std::vector<Eigen::Vector3d> out(rig.marker_names.size(),
                                   Eigen::Vector3d::Constant(std::nan("")));
  int found = 0;
  for (std::size_t m = 0; m < data.labels.size(); ++m) {
    const int at = rig.find_marker(data.labels[m]);
    if (at >= 0) out[std::size_t(at)] = mean[m], ++found;
  }
  if (found == 0)
    throw InputError(path, "",
                     "none of its labels is a marker of the rig (expected e.g. " +
                         rig.marker_names.front() + ")");
  return out;
}

int run_segment(Args& args) {
  auto out = args.option("--output", "-o");
  auto hand = args.option("--hand");
  auto markers = args.option("--markers");
  auto side = args.option("--template");
  auto marker_map = args.option("--marker-map");
  auto examples_path = args.option("--examples");
  auto scan_markers = args.option("--scan-markers");
  auto units = args.option("--mesh-units");
  auto rest = args.positionals();
  args.finish();
  if (rest.size() != 1) throw UsageError("expected one SCAN.ply|.obj|.stl|.off");
  if (!out) throw UsageError("missing -o DIR (the segment meshes' folder)");
  if (scan_markers && units)
    throw UsageError(
        "--mesh-units is for a scan already in the rig's frame; with --scan-markers "
        "the unit is found from the picked markers");
  if (units && *units != "mm" && *units != "cm" && *units != "m")
    throw UsageError("--mesh-units expects mm, cm or m, got '" + *units + "'");
  const double units_to_mm = units ? millimetres_per(*units) : 1.0;
  if (fs::exists(*out) && !fs::is_directory(*out))
    throw OutputError(*out, "is not a folder (expected the segment meshes' folder)");

  const HandRig rig = rig_for(hand, markers, side, marker_map);
  const std::string scan_path = rest[0];
  TriangleMesh scan = read_mesh(scan_path, scan_markers ? 1.0 : units_to_mm);
  std::optional<ScanPlacement> placement;
  if (scan_markers) {
    placement = place_scan(scan, picked_markers(*scan_markers, rig), rig, *scan_markers);
    scan = placed(std::move(scan), *placement);
    std::cout << "placed " << scan_path << " on the rig by " << placement->markers
              << " picked markers: unit " << placement->units << " (the markers lie "
              << fixed(placement->on_surface_mm, 1) << " mm from the scan at the median), fit rms "
              << fixed(placement->rms_mm, 2) << " mm\n";
  }
  std::vector<PostureExample> examples;
  if (examples_path) examples = read_examples(*examples_path, rig).examples;

  const SegmentedScan result = segment_scan(scan, rig, examples, scan_path);

  fs::create_directories(*out);
  std::vector<std::string> names;
  std::vector<TriangleMesh> preview;
  ordered_json pieces = ordered_json::array(), joints = ordered_json::array();
  std::cout << "joints "
            << (examples.empty()
                    ? "from the template's proportions"
                    : "from " + std::to_string(examples.size()) + " posture examples' motions")
            << "; " << scan.triangles.size() << " scan triangles into " << rig.segments.size()
            << " segments:\n";
  std::size_t open = 0;
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const ScanPiece& piece = result.pieces[n];
    const std::string& name = rig.segments[n].name;
    write_mesh(fs::path(*out) / (name + ".ply"), piece.mesh);
    names.push_back(name);
    TriangleMesh coloured = piece.scan_part;
    const Eigen::Vector3f c = segment_colour(int(n));
    coloured.colors.assign(coloured.vertex_count(), Eigen::Vector4f(c.x(), c.y(), c.z(), 1.0f));
    preview.push_back(std::move(coloured));
    const bool sound = piece.closed && piece.outward && !piece.self_intersecting;
    open += !sound;
    std::cout << "  " << std::left << std::setw(12) << name << std::right << std::setw(8)
              << piece.scan_triangles << " triangles, " << std::setw(7)
              << fixed(piece.scan_area_mm2, 0) << " mm² of scan, " << piece.cuts
              << (piece.cuts == 1 ? " cut of " : " cuts of ") << fixed(piece.cut_area_mm2, 0)
              << " mm², volume " << fixed(piece.volume_mm3 / 1000.0, 1) << " cm³"
              << (sound ? "" : "  (" + (piece.findings.empty() ? "" : piece.findings[0]) + ")")
              << "\n";
    pieces.push_back({{"segment", name},
                      {"file", name + ".ply"},
                      {"scan_triangles", piece.scan_triangles},
                      {"triangles", piece.mesh.triangles.size()},
                      {"scan_area_mm2", piece.scan_area_mm2},
                      {"cut_area_mm2", piece.cut_area_mm2},
                      {"cuts", piece.cuts},
                      {"volume_mm3", piece.volume_mm3},
                      {"closed", piece.closed},
                      {"outward", piece.outward},
                      {"self_intersecting", piece.self_intersecting},
                      {"findings", piece.findings}});
    if (rig.segments[n].parent >= 0) {
      const JointCentre& j = result.joints[n];
      joints.push_back({{"segment", name},
                        {"centre_mm", vector_json(j.centre_mm)},
                        {"prior_mm", vector_json(result.priors_mm[n])},
                        {"examples", j.examples},
                        {"observed", j.observed},
                        {"residual_mm", j.residual_mm}});
    }
  }
  MeshLayout layout;
  layout.description = "glovebake segment preview: one part per segment, rig frame, mm";
  // In a folder of its own, so `rig --meshes DIR` finds only the segments.
  fs::create_directories(fs::path(*out) / "preview");
  write_segment_meshes(fs::path(*out) / "preview" / "segments.ply", names, preview, layout);
  ordered_json report = {{"format", "glovebake-segment/1"},
                         {"scan", scan_path},
                         {"triangles", scan.triangles.size()},
                         {"joints_from", examples.empty() ? "template" : "examples"},
                         {"joints", joints},
                         {"pieces", pieces}};
  if (placement) {
    report["placement"] = {
        {"markers_file", *scan_markers},   {"units", placement->units},
        {"mm_per_unit", placement->scale}, {"markers", placement->markers},
        {"rms_mm", placement->rms_mm},     {"on_surface_mm", placement->on_surface_mm}};
  }
  AtomicFile file(fs::path(*out) / "segment-report.json");
  file.stream() << report.dump(2) << "\n";
  file.commit();
  std::cout << "wrote " << rig.segments.size() << " meshes, preview/segments.ply and "
            << "segment-report.json to " << *out << "\n";
  if (open > 0) {
    std::cerr << "glovebake: warning: " << open << (open == 1 ? " mesh does not" : " meshes do not")
              << " pass check_mesh (above); inspect them before baking\n";
  }
  return 0;
}

}  // namespace

const Command kSegmentCommand = {
    "segment", "split one hand scan into the rig's segment meshes",
    "usage: glovebake segment SCAN.ply|.obj|.stl|.off (--hand HAND.json | --markers REFERENCE\n"
    "       [--template right|left] [--marker-map MAP.json]) [--examples EXAMPLES.json]\n"
    "       [--scan-markers PICKED] [--mesh-units mm|cm|m] -o DIR\n\n"
    "Splits a scan of the hand in the reference pose (one closed surface, overlapping shells or\n"
    "an open scan cut at the forearm) into one closed mesh per segment, DIR/<segment>.ply in the\n"
    "rig's frame and millimetres, ready for `glovebake rig --meshes DIR`. The joints come from\n"
    "the posture examples' motions (--examples) and, where those cannot show them, from the\n"
    "standard template's proportions between the markers; each scan triangle goes to the\n"
    "segment past whose joint it lies and whose bone is nearest, the cuts are moved onto the\n"
    "scan's creases, and each piece is closed by caps. Also writes DIR/preview/segments.ply (the\n"
    "scan coloured by segment) and DIR/segment-report.json (docs/your-own-hand.md).\n\n"
    "options:\n"
    "  -o, --output DIR        the segment meshes' folder (created)\n"
    "  --hand HAND.json        the rig (its meshes are ignored)\n"
    "  --markers REFERENCE     or the template's rig over this open-hand capture\n"
    "  --template right|left   with --markers: which hand (default right)\n"
    "  --marker-map MAP.json   with --markers: the capture's labels of the template's markers\n"
    "  --examples FILE         posture examples: the joints from their motions\n"
    "  --scan-markers PICKED   the rig's markers picked on the scan (a marker file in its frame,\n"
    "                          millimetres): the scan is placed on the rig by them and its unit\n"
    "                          found; without it the scan must be in the rig's frame\n"
    "  --mesh-units mm|cm|m    without --scan-markers: the scan's unit (default mm)\n\n"
    "example: glovebake segment scan.ply --hand hand.json --examples examples.json -o meshes\n",
    run_segment};

}  // namespace glovebake::cli
