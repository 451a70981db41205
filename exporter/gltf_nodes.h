#pragma once
// Internal to the exporter: the node tree (one node per rig segment), the scene and the skin.

#include "core/camera.h"
#include "core/take_stream.h"
#include "exporter/gltf_buffer.h"
#include "exporter/gltf_model.h"

namespace glovebake::detail {

/// Nodes 0 .. segments − 1: the rig's segments in rig order, named after them, children as the
/// rig tree; the rest pose is pure translations (the root's: its pivot; a child's: its pivot
/// minus its parent's, glTF metres).
void write_nodes(tinygltf::Model& model, const RigPlacement& placement);

/// write_gltf_pose: every segment node's own TRS becomes `pose`'s one frame as a baked key
/// (node_keys: translation, and rotation unless at rest). Throws as node_keys for a bad motion.
void write_pose(tinygltf::Model& model, const RigPlacement& placement, const TakeStream& pose);

/// The one scene, named after the rig, default, with the root segment node.
void write_scene(tinygltf::Model& model, const HandRig& rig);

/// The camera node's glTF translation (metres) and rotation (x y z w) for an OpenCV
/// world→camera pose (rig frame, mm): camera → world with y and z negated.
struct CameraNodeTrs {
  Eigen::Vector3d translation_m;
  Eigen::Vector4d rotation_xyzw;
};
CameraNodeTrs camera_node_trs(const RigPlacement& placement, const RigidMotion& world_to_camera);

/// The studio camera: camera 0 and a scene-root node "camera" that carries it (glTF cameras look
/// down −Z with +Y up; OpenCV's down +Z with +Y down). After write_scene.
void write_camera(tinygltf::Model& model, const RigPlacement& placement,
                  const StudioCamera& camera);

/// Rig::skin: skin 0 over the segment nodes (joint j = node j, skeleton the root; bind pose =
/// rest pose: inverse bind matrix j = translate(−pivot_j)), and, when `skin_mesh` ≥ 0, the node
/// that carries that mesh with the skin: a scene root, not a joint, named as the mesh. After
/// write_nodes and write_scene.
void write_skin(tinygltf::Model& model, BufferWriter& writer, const RigPlacement& placement,
                int skin_mesh);

}  // namespace glovebake::detail
