#include "posing/example_transforms.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <span>
#include <string_view>

#include "core/errors.h"
#include "core/glove_take.h"
#include "core/hand_template.h"
#include "core/markers.h"

namespace glovebake {
namespace {

// Canonical sign: w > 0, or the first non-zero of (x, y, z) positive when w == 0.
Eigen::Quaterniond canonical_sign(const Eigen::Quaterniond& q) {
  const double c[4] = {q.w(), q.x(), q.y(), q.z()};
  for (double v : c) {
    if (v > 0.0) return q;
    if (v < 0.0) return Eigen::Quaterniond(-q.coeffs());
  }
  return q;
}

std::string rig_source(const HandRig& rig) { return rig.name.empty() ? "hand rig" : rig.name; }

void gather(const std::vector<int>& markers, const std::vector<Eigen::Vector3d>& positions,
            std::vector<Eigen::Vector3d>& out) {
  out.clear();
  for (int m : markers) out.push_back(positions[m]);
}

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

// Present (non-NaN) markers beyond kMaxCoordinateMm: a unit or a writer gone wrong, never a
// position; refused before registration squares them.
void check_coordinates(const HandRig& rig, const std::vector<Eigen::Vector3d>& positions,
                       const std::string& source, const std::string& place_prefix) {
  for (std::size_t m = 0; m < positions.size(); ++m) {
    for (int axis = 0; axis < 3; ++axis) {
      const double v = positions[m][axis];
      if (!(std::fabs(v) > kMaxCoordinateMm)) continue;  // NaN: missing, said elsewhere
      throw InputError(source, place_prefix + "marker " + rig.marker_names[m],
                       std::string(1, "xyz"[axis]) + " = " + number_text(v) +
                           " mm is beyond ±1e9 mm (1000 km): not a position in a capture volume");
    }
  }
}

void check_example(const HandRig& rig, const PostureExample& example) {
  if (example.phi.size() != rig.sensors.size()) {
    throw InputError(example.name, "",
                     "glove vector has " + std::to_string(example.phi.size()) +
                         " values, the rig has " + std::to_string(rig.sensors.size()) + " sensors");
  }
  if (example.markers_mm.size() != rig.marker_names.size()) {
    throw InputError(example.name, "",
                     "posture has " + std::to_string(example.markers_mm.size()) +
                         " markers, the rig has " + std::to_string(rig.marker_names.size()));
  }
  for (std::size_t s = 0; s < example.phi.size(); ++s) {
    if (std::fabs(example.phi[s]) > kMaxGloveMagnitude) {
      throw InputError(example.name, "sensor " + rig.sensors[s],
                       "glove value " + number_text(example.phi[s]) + " " + kGloveValueTooLarge);
    }
  }
  if (example.markers_file.empty()) {
    check_coordinates(rig, example.markers_mm, example.name, "");
  } else {
    check_coordinates(rig, example.markers_mm, example.markers_file,
                      "example " + example.name + ", ");
  }
  check_coordinates(rig, rig.reference_mm, rig_source(rig), "reference ");
}

}  // namespace

ExampleTransform example_transform(const HandRig& rig, int segment, const PostureExample& example,
                                   const RegisterOptions& options) {
  assert(segment >= 0 && segment < int(rig.segments.size()));
  assert(rig.reference_mm.size() == rig.marker_names.size());
  check_example(rig, example);
  const Segment& seg = rig.segments[segment];
  ExampleTransform out;
  out.name = example.name;
  if (seg.parent < 0) return out;

  assert(seg.sensor >= 0 && seg.sensor < int(rig.sensors.size()));
  out.phi = example.phi[seg.sensor];
  if (!std::isfinite(out.phi)) {
    throw InputError(example.name, "sensor " + rig.sensors[seg.sensor],
                     "glove value is not finite; segment " + seg.name + " is driven by it");
  }
  const Segment& parent = rig.segments[seg.parent];
  const std::string rig_name = rig_source(rig);
  // Marker errors name the capture file and the example (or only the example, made in memory).
  const std::string example_name =
      example.markers_file.empty() ? example.name : example.markers_file;
  const std::string example_place =
      example.markers_file.empty() ? "" : "example " + example.name + ", ";

  // Eq. 1 step (a): register posture k's parent markers onto the parent's reference markers.
  std::vector<Eigen::Vector3d> from, to;
  gather(parent.markers, example.markers_mm, from);
  gather(parent.markers, rig.reference_mm, to);
  const std::string parent_place = example_place + "segment " + parent.name;
  const RigidFit align = register_points(from, to, {example_name, rig_name, parent_place}, options);

  // Step (b): p'_k,j = align(p_k,j); fit p' ≈ R p_0 + c over segment n's markers.
  gather(seg.markers, rig.reference_mm, from);
  gather(seg.markers, example.markers_mm, to);
  for (Eigen::Vector3d& p : to) p = align.motion.apply(p);  // NaN stays NaN
  const std::string place = example_place + "segment " + seg.name;
  const RigidFit fit = register_points(from, to, {rig_name, example_name, place}, options);

  // Eq. 2: O_n = centroid of the parent's reference markers (the present ones).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  int count = 0;
  for (int m : parent.markers) {
    if (!rig.reference_mm[m].allFinite()) continue;
    origin += rig.reference_mm[m];
    ++count;
  }
  origin /= count;  // count >= 3: the parent registration above succeeded

  // R p0 + c = R (p0 − O) + t + O  ⇒  t = c + R O − O.
  out.motion.rotation = canonical_sign(fit.motion.rotation);
  out.motion.translation_mm = fit.motion.translation_mm + fit.motion.rotation * origin - origin;
  out.residual_mm = fit.rms_mm;
  return out;
}

std::vector<int> coupled_sensors(const HandRig& rig) {
  std::vector<char> drives(rig.sensors.size(), 0);
  for (const Segment& s : rig.segments) {
    if (s.sensor >= 0) drives[std::size_t(s.sensor)] = 1;
  }
  std::vector<int> out;
  for (std::size_t i = 0; i < drives.size(); ++i) {
    if (!drives[i]) out.push_back(int(i));
  }
  return out;
}

namespace {

// The words of a snake_case name: "thumb_index_abd" -> thumb, index, abd.
std::vector<std::string_view> words(std::string_view name) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0; start <= name.size();) {
    const std::size_t end = std::min(name.find('_', start), name.size());
    out.push_back(name.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace

std::vector<int> coupled_sensors(const HandRig& rig, int segment) {
  std::vector<int> all = coupled_sensors(rig);
  const std::span<const std::string_view> standard = template_sensors();
  for (int c : all) {
    if (std::find(standard.begin(), standard.end(), rig.sensors[std::size_t(c)]) == standard.end())
      return all;  // a glove of its own: no anatomy to go by, leave-one-out alone chooses
  }
  // The standard glove: a digit's joints take the sensors that name the digit (the abductions
  // beside it), the palms the wrist's. 16 examples let leave-one-out pick a distant sensor
  // that happens to co-vary in the grasps and then moves the joint wherever that sensor goes
  // (docs/fidelity.md, "Hand families").
  const std::string_view digit = words(rig.segments[std::size_t(segment)].name).front();
  const std::string_view side = digit == "palm" ? std::string_view("wrist") : digit;
  std::vector<int> out;
  for (int c : all) {
    const auto named = words(rig.sensors[std::size_t(c)]);
    if (std::find(named.begin(), named.end(), side) != named.end()) out.push_back(c);
  }
  return out;
}

std::vector<SegmentExamples> example_transforms(const HandRig& rig,
                                                std::span<const PostureExample> examples,
                                                const RegisterOptions& options) {
  std::vector<SegmentExamples> tables(rig.segments.size());
  std::vector<Eigen::Quaterniond> q(examples.size());
  for (std::size_t n = 0; n < rig.segments.size(); ++n) {
    const Segment& seg = rig.segments[n];
    SegmentExamples& table = tables[n];
    table.sensor = seg.sensor;
    const std::vector<int>& origin_markers =
        seg.parent < 0 ? seg.markers : rig.segments[seg.parent].markers;
    int count = 0;
    for (int m : origin_markers) {
      if (!rig.reference_mm[m].allFinite()) continue;
      table.origin_mm += rig.reference_mm[m];
      ++count;
    }
    if (count) table.origin_mm /= count;
    for (const PostureExample& example : examples) {
      table.examples.push_back(example_transform(rig, int(n), example, options));
    }
    if (seg.sensor >= 0) {  // coupled candidates: finite in every example (sizes checked above)
      for (int c : coupled_sensors(rig, int(n))) {
        const bool finite = std::all_of(
            examples.begin(), examples.end(),
            [&](const PostureExample& e) { return std::isfinite(e.phi[std::size_t(c)]); });
        if (finite) table.coupled_sensors.push_back(c);
      }
      for (std::size_t k = 0; k < examples.size(); ++k) {
        for (int c : table.coupled_sensors)
          table.examples[k].coupled_phi.push_back(examples[k].phi[std::size_t(c)]);
      }
    }
    for (std::size_t k = 0; k < examples.size(); ++k) q[k] = table.examples[k].motion.rotation;
    align_hemisphere(q);
    for (std::size_t k = 0; k < examples.size(); ++k) table.examples[k].motion.rotation = q[k];
  }
  return tables;
}

void align_hemisphere(std::span<Eigen::Quaterniond> q) {
  if (q.empty()) return;
  Eigen::Matrix4d scatter = Eigen::Matrix4d::Zero();
  for (const Eigen::Quaterniond& r : q) scatter += r.coeffs() * r.coeffs().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(scatter);
  const Eigen::Vector4d top = solver.eigenvectors().col(3);  // coeffs order (x, y, z, w)
  const Eigen::Quaterniond mean =
      canonical_sign(Eigen::Quaterniond(top[3], top[0], top[1], top[2]));
  for (Eigen::Quaterniond& r : q) {
    const double dot = r.coeffs().dot(mean.coeffs());
    if (dot < 0.0) {
      r.coeffs() = -r.coeffs();
    } else if (dot == 0.0) {
      r = canonical_sign(r);
    }
  }
}

}  // namespace glovebake
