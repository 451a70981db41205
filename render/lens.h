#pragma once
// The studio camera's projection (OpenCV's pinhole with radial and tangential distortion) and
// its inverse, for the ray tracer, the motion vectors and the tests. Pixel coordinates as
// OpenCV's: the centre of pixel (column i, row j) is (i, j), so it covers [i - 0.5, i + 0.5].

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "core/camera.h"

namespace glovebake::lens {

/// Distorted normalised coordinates (x'', y'') of the undistorted ones (x' = X/Z, y' = Y/Z).
inline Eigen::Vector2d distort(const StudioCamera& c, const Eigen::Vector2d& p) {
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  return {x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x),
          y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y};
}

/// The pixel of a camera-space point (mm; camera axes x right, y down, z forward); nothing for
/// a point not in front of the camera.
inline std::optional<Eigen::Vector2d> project_camera(const StudioCamera& c,
                                                     const Eigen::Vector3d& x_cam) {
  if (!(x_cam.z() > 0)) return std::nullopt;
  const Eigen::Vector2d d = distort(c, {x_cam.x() / x_cam.z(), x_cam.y() / x_cam.z()});
  return Eigen::Vector2d(c.fx * d.x() + c.cx, c.fy * d.y() + c.cy);
}

/// The pixel of a rig-frame point (mm).
inline std::optional<Eigen::Vector2d> project_world(const StudioCamera& c,
                                                    const Eigen::Vector3d& x_world) {
  return project_camera(c, c.world_to_camera.apply(x_world));
}

/// The derivative of distort() at `p` (2 × 2).
inline Eigen::Matrix2d distortion_jacobian(const StudioCamera& c, const Eigen::Vector2d& p) {
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  const double d_radial = c.k1 + r2 * (2 * c.k2 + 3 * c.k3 * r2);  // d radial / d r²
  const double off = 2 * x * y * d_radial + 2 * c.p1 * x + 2 * c.p2 * y;
  Eigen::Matrix2d j;
  j << radial + 2 * x * x * d_radial + 2 * c.p1 * y + 6 * c.p2 * x, off, off,
      radial + 2 * y * y * d_radial + 6 * c.p1 * y + 2 * c.p2 * x;
  return j;
}

/// The undistorted normalised coordinates seen at pixel (u, v): the ray (x', y', 1) in camera
/// space. Newton's method on the distortion from `start` (a nearby pixel's answer) or the
/// distorted point; nothing where it does not converge to 1e-12 (beyond the lens model's valid
/// field).
inline std::optional<Eigen::Vector2d> pixel_direction(const StudioCamera& c, double u, double v,
                                                      const Eigen::Vector2d* start = nullptr) {
  const Eigen::Vector2d target((u - c.cx) / c.fx, (v - c.cy) / c.fy);
  if (!c.has_distortion()) return target;
  Eigen::Vector2d p = start ? *start : target;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d f = distort(c, p) - target;
    if (f.lpNorm<Eigen::Infinity>() < 1e-12) return p;
    const Eigen::Matrix2d j = distortion_jacobian(c, p);
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    p -=
        Eigen::Vector2d(j(1, 1) * f.x() - j(0, 1) * f.y(), j(0, 0) * f.y() - j(1, 0) * f.x()) / det;
    if (!p.allFinite()) return std::nullopt;
  }
  return std::nullopt;
}

/// The lens inverted once per pixel corner of the image, (width + 1) × (height + 1) exact
/// pixel_direction()s, and a sample's ray inside a pixel interpolated bilinearly between its
/// four corners: the inverse distortion is smooth, so across one pixel that is within 2e-5
/// pixels of Newton's answer for the sample itself with the sample's camera (about what a float
/// ray direction resolves) and within 5e-4 pixels for a strong lens at a short focal length
/// (LensTest.PixelCorners*), at a fraction of the cost. Built for a camera with distortion only
/// (without, the inverse is exact and cheap anyway).
class PixelCorners {
 public:
  PixelCorners() = default;
  /// Rows first to last − 1 of corners (for building on several threads); build() does all.
  explicit PixelCorners(const StudioCamera& c)
      : width_(c.width),
        height_(c.height),
        corners_(std::size_t(c.width + 1) * std::size_t(c.height + 1)) {}
  void build_rows(const StudioCamera& c, int first, int last) {
    const Eigen::Vector2d none =
        Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    for (int j = first; j < last && j <= height_; ++j) {
      std::optional<Eigen::Vector2d> previous;
      for (int i = 0; i <= width_; ++i) {
        const auto d = pixel_direction(c, i - 0.5, j - 0.5, previous ? &*previous : nullptr);
        corners_[std::size_t(j) * std::size_t(width_ + 1) + std::size_t(i)] = d ? *d : none;
        previous = d;
      }
    }
  }
  bool empty() const { return corners_.empty(); }
  int rows() const { return height_ + 1; }

  /// The ray (x', y') at offset (ox, oy) ∈ [0, 1]² from pixel (x, y)'s top-left corner; nothing
  /// when a corner is beyond the lens model's valid field (then invert the sample itself).
  std::optional<Eigen::Vector2d> direction(int x, int y, double ox, double oy) const {
    const std::size_t stride = std::size_t(width_ + 1);
    const std::size_t k = std::size_t(y) * stride + std::size_t(x);
    const Eigen::Vector2d &c00 = corners_[k], &c10 = corners_[k + 1];
    const Eigen::Vector2d &c01 = corners_[k + stride], &c11 = corners_[k + stride + 1];
    const Eigen::Vector2d d =
        (1 - oy) * ((1 - ox) * c00 + ox * c10) + oy * ((1 - ox) * c01 + ox * c11);
    if (!d.allFinite()) return std::nullopt;
    return d;
  }

 private:
  int width_ = 0, height_ = 0;
  std::vector<Eigen::Vector2d> corners_;
};

}  // namespace glovebake::lens
