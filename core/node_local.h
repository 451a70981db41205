#pragma once
// A segment's node local to its parent's node: the one arithmetic of the exporter's channels
// (exporter/node_keys.cpp) and the reducer's (animation/reduce_keys.cpp), so that both store
// the same keys for the same motion.
//
// Segment n's node sits at its pivot: its world transform is W_n = M_n · Translation(pivot_n)
// for the posed motion M_n = (q_n, t_n), so the node's origin is o_n = q_n pivot_n + t_n and its
// rotation q_n. Its node-local TRS is L_n = W_p⁻¹ W_n: rotation q_p⁻¹ q_n and translation
// q_p⁻¹ (o_n − o_p), p the parent; a root's is its world transform. Rig axes and millimetres;
// the exporter moves the result to glTF's axes and metres.
//
// Plain values: the exporter calls these once per lane of its structure-of-arrays blocks, in
// loops the compiler vectorises; plain() and eigen() convert for the scalar code.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace glovebake::node_local {

struct Quaternion {
  double x, y, z, w;
};
struct Vector {
  double x, y, z;
};
/// A node's rotation (unit) and origin, in the world or local to its parent.
struct Node {
  Quaternion rotation;
  Vector origin_mm;
};

inline Quaternion plain(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
inline Vector plain(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Quaterniond eigen(const Quaternion& q) { return {q.w, q.x, q.y, q.z}; }
inline Eigen::Vector3d eigen(const Vector& v) { return {v.x, v.y, v.z}; }

/// q / |q|.
inline Quaternion unit(const Quaternion& q) {
  const double inverse = 1.0 / std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return {q.x * inverse, q.y * inverse, q.z * inverse, q.w * inverse};
}

/// q v q⁻¹ for a unit q: v + w c + u × c with c = 2 u × v (u = q's vector part).
inline Vector rotate(const Quaternion& q, const Vector& v) {
  const double cx = 2.0 * (q.y * v.z - q.z * v.y), cy = 2.0 * (q.z * v.x - q.x * v.z),
               cz = 2.0 * (q.x * v.y - q.y * v.x);
  return {v.x + q.w * cx + (q.y * cz - q.z * cy), v.y + q.w * cy + (q.z * cx - q.x * cz),
          v.z + q.w * cz + (q.x * cy - q.y * cx)};
}

/// The node of a posed motion (q, t): rotation q normalised, origin q pivot + t.
inline Node world(const Quaternion& q, const Vector& t_mm, const Vector& pivot_mm) {
  const Quaternion u = unit(q);
  const Vector r = rotate(u, pivot_mm);
  return {u, {r.x + t_mm.x, r.y + t_mm.y, r.z + t_mm.z}};
}

/// L = W_p⁻¹ W: rotation q_p⁻¹ q (unit to rounding, as both are; not normalised again: the
/// exporter's hot loop) and translation q_p⁻¹ (o − o_p).
inline Node local(const Node& parent, const Node& node) {
  const Quaternion& b = node.rotation;
  const Quaternion a{-parent.rotation.x, -parent.rotation.y, -parent.rotation.z, parent.rotation.w};
  const Quaternion product{
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z,
      a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
  const Vector offset{node.origin_mm.x - parent.origin_mm.x, node.origin_mm.y - parent.origin_mm.y,
                      node.origin_mm.z - parent.origin_mm.z};
  return {product, rotate(a, offset)};
}

}  // namespace glovebake::node_local
