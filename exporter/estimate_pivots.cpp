#include "exporter/estimate_pivots.h"

#include <Eigen/Cholesky>
#include <cassert>
#include <cstddef>
#include <vector>

namespace glovebake {
namespace {

constexpr double kRegularisationPerFrame = 1e-4;

Eigen::Vector3d marker_centroid_mm(const HandRig& rig, const Segment& segment) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (int m : segment.markers) {
    const Eigen::Vector3d& p = rig.reference_mm[static_cast<std::size_t>(m)];
    if (!p.allFinite()) continue;
    sum += p;
    ++count;
  }
  return count ? Eigen::Vector3d(sum / count) : Eigen::Vector3d::Zero();
}

}  // namespace

std::vector<std::size_t> pivot_sample_frames(std::size_t frame_count) {
  std::vector<std::size_t> frames;
  if (frame_count <= kPivotSampleFrames) {
    frames.resize(frame_count);
    for (std::size_t f = 0; f < frame_count; ++f) frames[f] = f;
    return frames;
  }
  frames.resize(kPivotSampleFrames);
  // floor(i · last / (N − 1)) in integers without overflow (last = q (N − 1) + r): the same
  // frames on every machine, ascending, distinct, the first and the last included.
  const std::size_t steps = kPivotSampleFrames - 1;
  const std::size_t q = (frame_count - 1) / steps;
  const std::size_t r = (frame_count - 1) % steps;
  for (std::size_t i = 0; i < kPivotSampleFrames; ++i) frames[i] = i * q + i * r / steps;
  return frames;
}

std::vector<Eigen::Vector3d> estimate_pivots_mm(const HandRig& rig,
                                                std::span<const PoseTrack> takes,
                                                double max_offset_mm) {
  std::vector<Eigen::Vector3d> pivots(rig.segments.size());
  std::vector<std::vector<std::size_t>> sample(takes.size());
  for (std::size_t t = 0; t < takes.size(); ++t)
    sample[t] = pivot_sample_frames(takes[t].frame_count());
  for (std::size_t s = 0; s < rig.segments.size(); ++s) {
    const Segment& segment = rig.segments[s];
    const Eigen::Vector3d c = marker_centroid_mm(rig, segment);
    pivots[s] = c;
    if (segment.parent < 0) continue;
    const auto parent = static_cast<std::size_t>(segment.parent);

    // Normal equations of Σ_f |A_f x + b_f|² + λ|x − c|², A_f = R_c − R_p, b_f = t_c − t_p.
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::size_t frames = 0;
    for (std::size_t t = 0; t < takes.size(); ++t) {
      const PoseTrack& take = takes[t];
      assert(take.segment_count == rig.segments.size());
      for (const std::size_t f : sample[t]) {
        const RigidMotion& child = take.at(f, s);
        const RigidMotion& up = take.at(f, parent);
        const Eigen::Matrix3d a =
            child.rotation.toRotationMatrix() - up.rotation.toRotationMatrix();
        const Eigen::Vector3d b = child.translation_mm - up.translation_mm;
        if (!a.allFinite() || !b.allFinite()) continue;
        normal += a.transpose() * a;
        rhs -= a.transpose() * b;
        ++frames;
      }
    }
    if (frames == 0) continue;
    const double lambda = kRegularisationPerFrame * static_cast<double>(frames);
    normal += lambda * Eigen::Matrix3d::Identity();
    rhs += lambda * c;
    const Eigen::Vector3d x = normal.ldlt().solve(rhs);
    if (x.allFinite() && (x - c).norm() <= max_offset_mm) pivots[s] = x;
  }
  return pivots;
}

std::vector<Eigen::Vector3d> estimate_pivots_mm(const HandRig& rig,
                                                std::span<const TakeStream> takes,
                                                double max_offset_mm) {
  std::vector<PoseTrack> samples;
  const std::size_t segments = rig.segments.size();
  for (const TakeStream& take : takes) {
    PoseTrack& sample = samples.emplace_back();
    sample.segment_count = segments;
    if (take.frames == 0) continue;
    const std::unique_ptr<MotionReader> reader = take.open();
    std::span<const RigidMotion> rows;
    std::size_t begin = 0;
    for (const std::size_t f : pivot_sample_frames(take.frames)) {
      if (rows.empty() || f >= begin + rows.size() / segments) {
        begin = f;
        rows = reader->read(f);
      }
      const auto row = rows.subspan((f - begin) * segments, segments);
      sample.motions.insert(sample.motions.end(), row.begin(), row.end());
    }
  }
  // (The sample of a take with at most kPivotSampleFrames frames is the whole take, so
  // estimate_pivots_mm uses every frame of it.)
  return estimate_pivots_mm(rig, std::span<const PoseTrack>(samples), max_offset_mm);
}

}  // namespace glovebake
