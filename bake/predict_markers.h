#pragma once
// The markers a model predicts for every frame of a prepared take: what `glovebake predict`
// writes, for checking a model against a marker capture of the same motion.

#include "bake/prepare_take.h"
#include "core/markers.h"
#include "posing/calibrate.h"

namespace glovebake {

/// Every rig marker at every frame of `prepared` (its uniform take: times k / fps from 0),
/// moved by the completed segment transforms, the root at prepared.root_motions (or at its
/// reference pose). Millimetres, rig frame.
MarkerData predict_markers(const HandModel& model, const PreparedTake& prepared);

}  // namespace glovebake
