#include "posing/register_points.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/errors.h"

namespace glovebake {
namespace {

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

// Centred-point singular values decide coincident / collinear; see RegisterOptions.
void check_spread(const Eigen::Matrix3d& scatter, int count, std::string_view source,
                  std::string_view place, const RegisterOptions& options) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d lambda = solver.eigenvalues().cwiseMax(0.0);  // ascending, σᵢ²
  const double spread_mm = std::sqrt(lambda.sum() / count);
  if (!(spread_mm >= options.min_spread_mm)) {
    throw InputError(std::string(source), std::string(place),
                     "markers are coincident (spread " + format_number(spread_mm) + " mm over " +
                         std::to_string(count) + " markers); cannot fix a rigid motion");
  }
  const double planarity = std::sqrt(lambda[1] / lambda[2]);
  if (!(planarity >= options.min_planarity)) {
    throw InputError(std::string(source), std::string(place),
                     "markers are collinear (second/first singular value " +
                         format_number(planarity) + " < " + format_number(options.min_planarity) +
                         "); the rotation about their line is undetermined");
  }
}

}  // namespace

RigidFit register_points(std::span<const Eigen::Vector3d> from_mm,
                         std::span<const Eigen::Vector3d> to_mm, const RegisterLabels& labels,
                         const RegisterOptions& options) {
  assert(from_mm.size() == to_mm.size());
  int from_present = 0, to_present = 0, count = 0;
  Eigen::Vector3d from_sum = Eigen::Vector3d::Zero(), to_sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < from_mm.size(); ++i) {
    const bool a = from_mm[i].allFinite(), b = to_mm[i].allFinite();
    from_present += a;
    to_present += b;
    if (!a || !b) continue;
    from_sum += from_mm[i];
    to_sum += to_mm[i];
    ++count;
  }
  const std::string total = std::to_string(from_mm.size());
  if (from_present < 3) {
    throw InputError(std::string(labels.from_source), std::string(labels.place),
                     "only " + std::to_string(from_present) + " of " + total +
                         " markers present; a rigid motion needs 3");
  }
  if (to_present < 3) {
    throw InputError(std::string(labels.to_source), std::string(labels.place),
                     "only " + std::to_string(to_present) + " of " + total +
                         " markers present; a rigid motion needs 3");
  }
  if (count < 3) {
    throw InputError(std::string(labels.from_source), std::string(labels.place),
                     "only " + std::to_string(count) + " of " + total +
                         " markers present in both this posture and the reference; a rigid "
                         "motion needs 3");
  }
  const Eigen::Vector3d from_centroid = from_sum / count, to_centroid = to_sum / count;

  Eigen::Matrix3d from_scatter = Eigen::Matrix3d::Zero(), to_scatter = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();  // H = Σ a bᵀ, a = from − c_from, b = to − c_to
  for (std::size_t i = 0; i < from_mm.size(); ++i) {
    if (!from_mm[i].allFinite() || !to_mm[i].allFinite()) continue;
    const Eigen::Vector3d a = from_mm[i] - from_centroid, b = to_mm[i] - to_centroid;
    from_scatter += a * a.transpose();
    to_scatter += b * b.transpose();
    cross += a * b.transpose();
  }
  check_spread(from_scatter, count, labels.from_source, labels.place, options);
  check_spread(to_scatter, count, labels.to_source, labels.place, options);

  // Kabsch: H = U Σ Vᵀ, R = V diag(1, 1, d) Uᵀ with d = sign det(V Uᵀ) (no reflection).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& u = svd.matrixU();
  const Eigen::Matrix3d& v = svd.matrixV();
  Eigen::Vector3d d(1.0, 1.0, (v * u.transpose()).determinant() < 0.0 ? -1.0 : 1.0);

  RigidFit fit;
  fit.motion.rotation = Eigen::Quaterniond(Eigen::Matrix3d(v * d.asDiagonal() * u.transpose()));
  fit.motion.rotation.normalize();
  fit.motion.translation_mm = to_centroid - fit.motion.rotation * from_centroid;
  fit.point_count = count;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < from_mm.size(); ++i) {
    if (!from_mm[i].allFinite() || !to_mm[i].allFinite()) continue;
    sum_sq += (fit.motion.apply(from_mm[i]) - to_mm[i]).squaredNorm();
  }
  fit.rms_mm = std::sqrt(sum_sq / count);
  return fit;
}

}  // namespace glovebake
