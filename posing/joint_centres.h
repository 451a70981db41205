#pragma once
// Functional joint centres (beyond the paper; `glovebake segment`): where each segment turns
// about its parent, from the posture examples' relative motions. A single static pose cannot
// show a joint; the examples can, up to what they leave unobserved (a hinge's position along its
// own axis), which a prior fills.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "core/examples.h"
#include "core/hand.h"
#include "posing/example_transforms.h"

namespace glovebake {

struct JointCentre {
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();  // rig frame, pose 0
  int examples = 0;          // that turned the joint by more than kMinJointTurnDeg
  double residual_mm = 0.0;  // rms of |R_k (c − O) + t_k + O − c| over them
  double observed = 0.0;     // 0..1: how much of the centre the examples fixed (the smallest
                             // singular value of the stacked (I − R_k), over the largest)
  Eigen::Vector3d hinge_axis = Eigen::Vector3d::Zero();  // unit when observed < kObservedJoint
};

/// Examples turning a joint less than this (degrees) tell nothing of its centre.
inline constexpr double kMinJointTurnDeg = 10.0;
/// Below this JointCentre::observed the joint is taken as a hinge whose position along its axis
/// the examples do not show.
inline constexpr double kObservedJoint = 0.15;

/// Per rig segment (parents first; the root's entry is its prior): the point c that every
/// example's relative motion x ↦ R_k (x − O) + t_k + O leaves in place (SCoRE's fixed point,
/// one segment relative to its parent), in least squares with a slight pull (`prior_weight`)
/// toward prior_mm[n]. A hinge (observed < kObservedJoint) shows no position along its axis:
/// there the centre is where the axis passes closest to the way from the parent's joint to the
/// segment's own marker centroid (a finger's middle for its hinges, the carpus for the palm
/// arch, whose axis runs along the palm). With no example that turns the joint: the prior.
/// Precondition: tables from example_transforms for `rig`, prior_mm one per segment.
std::vector<JointCentre> joint_centres(const HandRig& rig, std::span<const SegmentExamples> tables,
                                       std::span<const Eigen::Vector3d> prior_mm,
                                       double prior_weight = 1e-4);

}  // namespace glovebake
