#include "core/marker_spread.h"

#include <Eigen/SVD>
#include <cmath>

namespace glovebake {

double marker_spread_mm(std::span<const Eigen::Vector3d> points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= double(points.size());
  Eigen::MatrixXd centred(3, points.size());
  for (std::size_t i = 0; i < points.size(); ++i) centred.col(Eigen::Index(i)) = points[i] - mean;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
  return svd.singularValues()(1) / std::sqrt(double(points.size()));
}

}  // namespace glovebake
