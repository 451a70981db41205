#include "samples/hand_model.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace glovebake::sample_model {
namespace {

using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;

Vector3d unit(double x, double y, double z) { return Vector3d(x, y, z).normalized(); }

// Rotation of `v` about the unit `axis` by `deg`.
Vector3d rotated(const Vector3d& v, const Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * kDeg, axis.normalized()) * v;
}

// Adult right hand, bone (joint-to-joint) lengths after Buryanov & Kotiuk 2010, widths and
// thicknesses of a medium male hand. Per finger: MCP centre, splay (radial positive) and the
// tilt of its flexion axis about the dorsal axis (fingers converge toward the scaphoid).
struct FingerSpec {
  const char* name;
  Vector3d mcp;
  double splay_deg;
  double axis_tilt_deg;
  double axis_roll_deg;  // obliquity of the flexion axis about the bone
  std::array<double, 3> lengths;
  double width, thickness;  // proximal phalanx base
  double twist_per_deg;     // axial rotation with MCP flexion (ring, little supinate)
  double mcp_slide_long, mcp_slide_palmar;
};

const FingerSpec kFingers[4] = {
    {"index", {-27.0, 90.0, 0.0}, 4.0, 2.0, 3.0, {43.0, 25.0, 21.0}, 18.0, 17.0, 0.0, 4.5, 3.5},
    {"middle", {-8.0, 93.0, 0.0}, 0.0, -2.0, 1.5, {47.0, 29.0, 22.0}, 18.0, 17.0, 0.02, 4.5, 3.5},
    {"ring", {10.0, 88.0, 0.0}, -4.0, -6.0, -2.0, {44.0, 28.0, 21.0}, 17.0, 16.0, 0.06, 4.0, 3.2},
    {"little",
     {26.5, 79.0, 0.0},
     -9.0,
     -10.0,
     -4.0,
     {35.0, 21.0, 19.0},
     15.0,
     14.0,
     0.10,
     3.6,
     2.8},
};

constexpr int kFingerDof[4] = {kIndexAbd, kMiddleAbd, kRingAbd, kLittleAbd};

CrossSection section(double lateral, double dorsal, double width, double thickness) {
  return {lateral, dorsal, width / 2.0, thickness / 2.0};
}

CrossSection blend(const CrossSection& a, const CrossSection& b, double s) {
  return {a.lateral_centre + s * (b.lateral_centre - a.lateral_centre),
          a.dorsal_centre + s * (b.dorsal_centre - a.dorsal_centre),
          a.half_width + s * (b.half_width - a.half_width),
          a.half_thickness + s * (b.half_thickness - a.half_thickness)};
}

// A phalanx or metacarpal: a tapered rounded capsule from `base` along `distal`.
SegmentShape capsule(const Vector3d& base, const Vector3d& distal, const Vector3d& dorsal_hint,
                     double length, double width0, double thick0, double width1, double thick1,
                     bool tip) {
  SegmentShape s;
  s.origin = base;
  s.distal = distal.normalized();
  s.dorsal = (dorsal_hint - dorsal_hint.dot(s.distal) * s.distal).normalized();
  s.lateral = s.distal.cross(s.dorsal);
  // Soft tissue sits palmar of the bone, so the section centre is a little palmar of the axis.
  s.start = section(0.0, -0.08 * thick0, width0, thick0);
  s.middle = section(0.0, -0.10 * (thick0 + thick1) / 2.0, 0.94 * (width0 + width1) / 2.0,
                     0.92 * (thick0 + thick1) / 2.0);
  s.end = section(0.0, (tip ? -0.14 : -0.08) * thick1, width1, thick1);
  s.y0 = 0.0;
  s.y1 = tip ? 0.8 * length : length;
  s.cap0 = 0.45 * width0;
  s.cap1 = tip ? 0.85 * width1 : 0.45 * width1;
  s.around = 32;
  s.body_rings = 15;
  s.cap_rings = 7;
  return s;
}

JointModel hinge(const Vector3d& centre, const Vector3d& distal, const Vector3d& dorsal, int dof,
                 double tilt_deg, double roll_deg, double slide_long, double slide_palmar) {
  JointModel j;
  j.centre = centre;
  j.primary_dof = dof;
  // Flexion turns distal toward palmar: the axis is dorsal × distal, made oblique.
  Vector3d axis = dorsal.cross(distal).normalized();
  axis = rotated(axis, dorsal, tilt_deg);
  axis = rotated(axis, distal, roll_deg);
  j.primary_axis = axis;
  j.twist_axis = distal;
  j.long_dir = distal;
  j.palmar_dir = -dorsal;
  j.slide_long_mm = slide_long;
  j.slide_palmar_mm = slide_palmar;
  return j;
}

// The sample's joints as `design` asks for them: without slide or twist, or rolling further
// with an axis that turns.
void apply_joint_design(JointDesign design, JointModel& joint) {
  switch (design) {
    case JointDesign::sliding:
      return;
    case JointDesign::hinge:
      joint.slide_long_mm = joint.slide_palmar_mm = 0.0;
      joint.twist_per_deg = 0.0;
      return;
    case JointDesign::rolling:
      joint.slide_long_mm *= 2.2;
      joint.slide_palmar_mm *= 2.2;
      joint.axis_drift_per_deg = 0.12;
      return;
  }
}

std::vector<SegmentModel> make_segments(const HandDesign& design) {
  std::vector<SegmentModel> segs;
  const Vector3d z = Vector3d::UnitZ();

  // Forearm stub: an elliptical, tapering cylinder ending just proximal of the wrist.
  SegmentModel forearm;
  forearm.name = "forearm";
  forearm.shape.y0 = -110.0;
  forearm.shape.y1 = -8.0;
  forearm.shape.cap0 = 4.0;
  forearm.shape.cap1 = 10.0;
  forearm.shape.start = section(-3.0, -3.0, 66.0, 50.0);
  forearm.shape.middle = section(-3.0, -2.5, 60.0, 44.0);
  forearm.shape.end = section(-3.0, -2.0, 56.0, 36.0);
  forearm.shape.around = 48;
  forearm.shape.body_rings = 18;
  forearm.sites = {{{0.30, -0.45}, {0.30, 0.45}, {0.82, 0.0}}};
  segs.push_back(forearm);

  // Radial palm (index + middle metacarpals): a rounded slab from the carpus to the knuckles.
  SegmentModel palm;
  palm.name = "palm";
  palm.parent = 0;
  palm.sensor = "wrist_flex";
  palm.shape.y0 = 8.0;
  palm.shape.y1 = 86.0;
  palm.shape.cap0 = 9.0;
  palm.shape.cap1 = 8.0;
  palm.shape.start = section(-14.0, -2.0, 32.0, 27.0);
  palm.shape.middle = section(-17.0, -2.5, 37.0, 27.0);
  palm.shape.end = section(-18.0, -1.5, 38.0, 22.0);
  palm.shape.exponent = 3.0;
  palm.shape.around = 48;
  palm.shape.body_rings = 20;
  palm.sites = {{{0.86, -0.55}, {0.86, 0.55}, {0.18, 0.05}}};
  palm.joint.centre = Vector3d(-4.0, 0.0, -2.0);
  palm.joint.primary_dof = kWristFlex;
  palm.joint.primary_axis = -Vector3d::UnitX();
  palm.joint.secondary_dof = kWristAbd;
  palm.joint.secondary_axis = unit(0.0, 0.08, 1.0);
  palm.joint.slide_long_mm = 4.0;  // the midcarpal and radiocarpal rows share the motion
  palm.joint.slide_palmar_mm = 4.0;
  palm.joint.slide_range_deg = 70.0;
  segs.push_back(palm);

  // Ulnar palm (ring + little metacarpals), cupped by palm_arch about an oblique axis between
  // the third and fourth metacarpals, so the little finger's knuckle moves most.
  SegmentModel ulnar;
  ulnar.name = "palm_ulnar";
  ulnar.parent = 1;
  ulnar.sensor = "palm_arch";
  ulnar.shape.y0 = 10.0;
  ulnar.shape.y1 = 78.0;
  ulnar.shape.cap0 = 9.0;
  ulnar.shape.cap1 = 8.0;
  ulnar.shape.start = section(13.0, -2.0, 26.0, 26.0);
  ulnar.shape.middle = section(16.5, -2.5, 33.0, 25.0);
  ulnar.shape.end = section(18.0, -1.5, 34.0, 21.0);
  ulnar.shape.exponent = 3.0;
  ulnar.shape.around = 40;
  ulnar.shape.body_rings = 18;
  ulnar.sites = {{{0.88, -0.5}, {0.80, 0.6}, {0.2, 0.0}}};
  ulnar.joint.centre = Vector3d(3.0, 12.0, -2.0);
  ulnar.joint.primary_dof = kPalmArch;
  ulnar.joint.primary_axis = unit(-0.25, 1.0, 0.0);
  ulnar.joint.twist_axis = unit(-0.25, 1.0, 0.0);
  ulnar.joint.long_dir = Vector3d::UnitX();
  ulnar.joint.slide_long_mm = -2.0;  // the fourth/fifth CMC joints glide radially as they cup
  ulnar.joint.slide_palmar_mm = 2.0;
  ulnar.joint.slide_range_deg = 30.0;
  segs.push_back(ulnar);

  // Thumb: metacarpal from the trapezium, nail facing radially-dorsally in the flat hand.
  const Vector3d cmc(-22.0, 20.0, -8.0);
  const Vector3d thumb_dir = unit(-0.63, 0.77, -0.08);
  const Vector3d nail =
      (unit(-0.55, 0.0, 0.83) - unit(-0.55, 0.0, 0.83).dot(thumb_dir) * thumb_dir).normalized();
  const double thumb_scale = design.digit_length_scale[0];
  const std::array<double, 3> thumb_len = {45.0 * thumb_scale, 31.0 * thumb_scale,
                                           27.0 * thumb_scale};
  const Vector3d thumb_mcp = cmc + thumb_len[0] * thumb_dir;
  const Vector3d thumb_ip = thumb_mcp + thumb_len[1] * thumb_dir;

  SegmentModel meta;
  meta.name = "thumb_meta";
  meta.parent = 1;
  meta.sensor = "thumb_roll";
  meta.shape = capsule(cmc, thumb_dir, nail, thumb_len[0], 27.0, 24.0, 22.0, 19.0, false);
  meta.shape.start.dorsal_centre = -4.0;  // thenar bulk on the palmar side
  meta.shape.middle.dorsal_centre = -4.5;
  meta.shape.start.lateral_centre = 2.0;
  meta.shape.middle.lateral_centre = 2.0;
  meta.shape.cap0 = 10.0;
  meta.sites = {{{0.35, -0.5}, {0.35, 0.5}, {0.85, 0.0}}};
  meta.joint.centre = cmc;
  meta.joint.primary_dof = kThumbRoll;
  meta.joint.primary_axis = unit(0.15, -1.0, 0.1);  // along the index metacarpal, palm side
  meta.joint.secondary_dof = kThumbAbd;
  meta.joint.secondary_axis = unit(0.1, 0.0, 1.0);
  meta.joint.secondary_inside = true;
  meta.joint.twist_axis = thumb_dir;
  meta.joint.twist_per_deg = 0.25;  // the metacarpal pronates as it opposes
  meta.joint.long_dir = thumb_dir;
  meta.joint.palmar_dir = -nail;
  meta.joint.slide_long_mm = 3.0;  // saddle joint: rolls and glides on the trapezium
  meta.joint.slide_palmar_mm = 2.5;
  meta.joint.slide_range_deg = 70.0;
  segs.push_back(meta);

  SegmentModel tprox;
  tprox.name = "thumb_prox";
  tprox.parent = 3;
  tprox.sensor = "thumb_mcp";
  tprox.shape = capsule(thumb_mcp, thumb_dir, nail, thumb_len[1], 21.0, 19.0, 19.0, 17.0, false);
  tprox.sites = {{{0.3, -0.55}, {0.3, 0.55}, {0.8, 0.0}}};
  tprox.joint = hinge(thumb_mcp, thumb_dir, nail, kThumbMcp, -4.0, 2.0, 3.5, 3.0);
  tprox.joint.slide_range_deg = 60.0;
  segs.push_back(tprox);

  SegmentModel tdist;
  tdist.name = "thumb_dist";
  tdist.parent = 4;
  tdist.sensor = "thumb_ip";
  tdist.shape = capsule(thumb_ip, thumb_dir, nail, thumb_len[2], 19.5, 16.0, 17.0, 13.0, true);
  tdist.sites = {{{0.2, -0.6}, {0.2, 0.6}, {0.78, 0.0}}};
  tdist.joint = hinge(thumb_ip, thumb_dir, nail, kThumbIp, 3.0, 0.0, 2.0, 1.5);
  segs.push_back(tdist);

  static const char* const kPhalanx[3] = {"prox", "mid", "dist"};
  static const char* const kJoint[3] = {"mcp", "pip", "pip"};  // no DIP sensor
  for (int f = 0; f < 4; ++f) {
    FingerSpec spec = kFingers[f];
    for (double& length : spec.lengths) length *= design.digit_length_scale[f + 1];
    const Vector3d dir = rotated(Vector3d::UnitY(), z, spec.splay_deg);
    const double w = spec.width, h = spec.thickness;
    const std::array<std::array<double, 4>, 3> size = {{{w, h, 0.88 * w, 0.86 * h},
                                                        {0.87 * w, 0.85 * h, 0.8 * w, 0.76 * h},
                                                        {0.78 * w, 0.74 * h, 0.72 * w, 0.62 * h}}};
    Vector3d joint = spec.mcp;
    for (int k = 0; k < 3; ++k) {
      SegmentModel seg;
      seg.name = std::string(spec.name) + "_" + kPhalanx[k];
      seg.parent = k == 0 ? (f < 2 ? 1 : 2) : static_cast<int>(segs.size()) - 1;
      seg.sensor = std::string(spec.name) + "_" + kJoint[k];
      seg.shape = capsule(joint, dir, z, spec.lengths[k], size[k][0], size[k][1], size[k][2],
                          size[k][3], k == 2);
      seg.sites = k == 2 ? std::array<MarkerSite, 3>{{{0.2, -0.6}, {0.2, 0.6}, {0.8, 0.0}}}
                         : std::array<MarkerSite, 3>{{{0.28, -0.55}, {0.28, 0.55}, {0.8, 0.0}}};
      const int dof = kFingerDof[f] + 1 + k;  // mcp, pip, dip follow abd in the Dof enum
      if (k == 0) {
        seg.joint = hinge(joint, dir, z, dof, spec.axis_tilt_deg, spec.axis_roll_deg,
                          spec.mcp_slide_long, spec.mcp_slide_palmar);
        seg.joint.secondary_dof = kFingerDof[f];
        seg.joint.secondary_axis = z;
        seg.joint.twist_per_deg = spec.twist_per_deg;
      } else if (k == 1) {
        seg.joint =
            hinge(joint, dir, z, dof, 0.5 * spec.axis_tilt_deg, 0.5 * spec.axis_roll_deg, 2.5, 2.0);
      } else {
        seg.joint = hinge(joint, dir, z, dof, 0.3 * spec.axis_tilt_deg, 0.0, 1.8, 1.2);
      }
      segs.push_back(seg);
      joint += spec.lengths[k] * dir;
    }
  }
  for (std::size_t i = 1; i < segs.size(); ++i) apply_joint_design(design.joints, segs[i].joint);
  return segs;
}

}  // namespace

CrossSection section_at(const SegmentShape& shape, double t) {
  // Smooth blend: start -> middle over t in [0, .5], middle -> end over [.5, 1].
  auto smooth = [](double s) { return s * s * (3.0 - 2.0 * s); };
  if (t <= 0.5) return blend(shape.start, shape.middle, smooth(t / 0.5));
  return blend(shape.middle, shape.end, smooth((t - 0.5) / 0.5));
}

double spow(double v, double p) { return std::copysign(std::pow(std::abs(v), p), v); }

const std::vector<std::string>& sensor_names() {
  static const std::vector<std::string> names = {
      "thumb_roll", "thumb_mcp",       "thumb_ip",         "index_mcp",       "index_pip",
      "middle_mcp", "middle_pip",      "ring_mcp",         "ring_pip",        "little_mcp",
      "little_pip", "thumb_index_abd", "index_middle_abd", "middle_ring_abd", "ring_little_abd",
      "palm_arch",  "wrist_flex",      "wrist_abd"};
  return names;
}

std::vector<SegmentModel> segment_models(const HandDesign& design) { return make_segments(design); }

void surface_at(const SegmentShape& shape, double t, double phi, Vector3d& point,
                Vector3d& normal) {
  const CrossSection c = section_at(shape, t);
  const double p = 2.0 / shape.exponent;
  const double cx = std::cos(phi), sz = std::sin(phi);
  const double x = c.half_width * spow(cx, p), z = c.half_thickness * spow(sz, p);
  // Gradient of |x/a|^n + |z/b|^n, the outward normal of the section.
  const double n = shape.exponent;
  const double gx = spow(x / c.half_width, n - 1.0) / c.half_width;
  const double gz = spow(z / c.half_thickness, n - 1.0) / c.half_thickness;
  const double y = shape.y0 + t * (shape.y1 - shape.y0);
  point = shape.origin + (c.lateral_centre + x) * shape.lateral + y * shape.distal +
          (c.dorsal_centre + z) * shape.dorsal;
  // The body tapers, so the true normal tilts a little along the axis; the section normal is
  // close enough for lifting markers off the skin.
  normal = (gx * shape.lateral + gz * shape.dorsal).normalized();
}

Vector3d marker_position(const SegmentShape& shape, const MarkerSite& site) {
  assert(site.lateral_fraction > -1.0 && site.lateral_fraction < 1.0);
  // Angle whose superellipse point has lateral offset lateral_fraction · half width.
  const double cos_phi = spow(site.lateral_fraction, shape.exponent / 2.0);
  const double phi = std::acos(cos_phi);  // in (0, π): the dorsal half
  Vector3d point, normal;
  surface_at(shape, site.t, phi, point, normal);
  return point + kMarkerLiftMm * normal;
}

Eigen::Isometry3d joint_motion(const JointModel& joint, const HandPosture& posture) {
  const double primary = joint.primary_dof >= 0 ? posture.angles_deg[joint.primary_dof] : 0.0;
  const double secondary = joint.secondary_dof >= 0 ? posture.angles_deg[joint.secondary_dof] : 0.0;
  const Vector3d axis =
      joint.axis_drift_per_deg == 0.0
          ? joint.primary_axis
          : rotated(joint.primary_axis, joint.long_dir, joint.axis_drift_per_deg * primary);
  const Eigen::Matrix3d r_primary = Eigen::AngleAxisd(primary * kDeg, axis).matrix();
  const Eigen::Matrix3d r_secondary =
      Eigen::AngleAxisd(secondary * kDeg, joint.secondary_axis).matrix();
  const Eigen::Matrix3d r_twist =
      Eigen::AngleAxisd(joint.twist_per_deg * primary * kDeg, joint.twist_axis).matrix();
  Eigen::Matrix3d rotation, outer;
  if (joint.secondary_inside) {
    rotation = r_primary * r_secondary * r_twist;
    outer = r_primary;
  } else {
    rotation = r_secondary * r_primary * r_twist;
    outer = r_secondary;
  }
  // The instantaneous centre of rotation moves with flexion (joint surfaces roll and glide), so
  // no fixed point reproduces this motion.
  const double r = primary / joint.slide_range_deg;
  const Vector3d slide =
      r * std::abs(r) *
      (joint.slide_long_mm * joint.long_dir + joint.slide_palmar_mm * joint.palmar_dir);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = rotation;
  motion.translation() = joint.centre + outer * slide - rotation * joint.centre;
  return motion;
}

std::vector<Eigen::Isometry3d> segment_poses(const std::vector<SegmentModel>& segments,
                                             const HandPosture& posture) {
  std::vector<Eigen::Isometry3d> poses(segments.size(), Eigen::Isometry3d::Identity());
  for (std::size_t i = 1; i < segments.size(); ++i) {
    poses[i] = poses[segments[i].parent] * joint_motion(segments[i].joint, posture);
  }
  return poses;
}

}  // namespace glovebake::sample_model
