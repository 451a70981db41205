#pragma once
// Internal to the exporter: the segment meshes as glTF meshes, their primitives (plain or
// KHR_draco_mesh_compression) and their materials, textures and images.

#include <span>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "exporter/gltf_buffer.h"
#include "exporter/gltf_model.h"
#include "exporter/write_gltf.h"

namespace glovebake::detail {

/// The rig's segment meshes (`meshes`, one per segment, as write_gltf.h takes them) in glTF
/// units and axes: with Rig::nodes one mesh per segment, relative to its pivot and set as its
/// node's mesh (after write_nodes); with Rig::skin one mesh of one primitive per segment, in
/// the rig's rest frame, each vertex weighted 1.0 to its segment's joint. Primitives are
/// plain or Draco-compressed (options.draco, which also declares the extension as required);
/// materials, textures and images are added as primitives first use them. A mesh without
/// triangles gives no primitive. Warnings (meshless segments, recomputed normals, clamped
/// colours, unused textures) go to `warnings`; bad mesh data throws InputError naming the
/// segment's mesh_path.
/// @return the skin mesh's index; -1 with Rig::nodes or when no segment has triangles
int write_meshes(tinygltf::Model& model, BufferWriter& writer, const RigPlacement& placement,
                 std::span<const TriangleMesh> meshes, const GltfOptions& options,
                 std::vector<std::string>& warnings);

}  // namespace glovebake::detail
