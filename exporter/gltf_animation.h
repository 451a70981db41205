#pragma once
// Internal to the exporter: one glTF animation per take, its samplers and channels.

#include <cstddef>
#include <functional>

#include "core/take_stream.h"
#include "exporter/gltf_buffer.h"
#include "exporter/gltf_model.h"
#include "exporter/node_keys.h"
#include "exporter/write_gltf.h"

namespace glovebake::detail {

/// One animation named after `take` (frames ≥ 1, fps checked), after write_nodes: LINEAR
/// samplers over one time accessor per distinct frame list, and per segment node a
/// translation and a rotation channel (write_gltf.h), in segment order. The keys come from
/// node_keys (every frame, or one when the channel is constant), or from the take's key
/// selection (its own values when it has them, normalised shorts when it says so; else the
/// take's keys at the selected frames). A channel of one key at the node's rest value is
/// omitted; an animation that would have no channel gets one rest key of the root (and a
/// warning). Counts and warnings go to `summary`.
/// `threads` and `progress` (may be empty; frames of this take done) are node_keys'.
/// @return the take's keys: the buffer references them until it is written
TakeKeys write_animation(tinygltf::Model& model, BufferWriter& writer,
                         const RigPlacement& placement, const TakeStream& take, unsigned threads,
                         const std::function<void(std::size_t)>& progress, GltfSummary& summary);

}  // namespace glovebake::detail
