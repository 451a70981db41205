#include "exporter/gltf_nodes.h"

#include <cmath>
#include <cstring>
#include <utility>

namespace glovebake::detail {

void write_nodes(tinygltf::Model& model, const RigPlacement& placement) {
  const HandRig& rig = placement.rig;
  const std::size_t segments = rig.segments.size();
  model.nodes.resize(segments);
  for (std::size_t s = 0; s < segments; ++s) {
    tinygltf::Node& node = model.nodes[s];
    node.name = rig.segments[s].name;
    const int parent = rig.segments[s].parent;
    Eigen::Vector3d local = placement.pivot_m(s);
    if (parent >= 0) {
      local -= placement.pivot_m(static_cast<std::size_t>(parent));
      model.nodes[static_cast<std::size_t>(parent)].children.push_back(static_cast<int>(s));
    }
    node.translation = {local[0], local[1], local[2]};
  }
}

void write_pose(tinygltf::Model& model, const RigPlacement& placement, const TakeStream& pose) {
  // The pose as the nodes' own TRS: the local keys of a one-frame take.
  const TakeKeys local = node_keys(placement.rig, pose, placement.axes, placement.pivots_mm, 1);
  for (std::size_t s = 0; s < placement.rig.segments.size(); ++s) {
    const Eigen::Vector3d& t = local.nodes[s].first_translation;
    model.nodes[s].translation = {t[0], t[1], t[2]};
    if (!is_identity(local.nodes[s].first_rotation)) {
      const Eigen::Vector4d q = local.nodes[s].first_rotation.coeffs().normalized();  // x y z w
      model.nodes[s].rotation = {q[0], q[1], q[2], q[3]};
    }
  }
}

void write_scene(tinygltf::Model& model, const HandRig& rig) {
  model.scenes.emplace_back();
  model.scenes[0].name = rig.name;
  model.scenes[0].nodes.push_back(0);
  model.defaultScene = 0;
}

CameraNodeTrs camera_node_trs(const RigPlacement& placement, const RigidMotion& world_to_camera) {
  // Camera → world: x_world = Rᵀ (x_cv − t); glTF camera axes = OpenCV's with y, z negated.
  const Eigen::Matrix3d r = world_to_camera.rotation.toRotationMatrix();
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Quaterniond q(Eigen::Matrix3d(placement.axes * r.transpose() * flip));
  return {kMmToM * (placement.axes * (-(r.transpose() * world_to_camera.translation_mm))),
          q.normalized().coeffs()};
}

void write_camera(tinygltf::Model& model, const RigPlacement& placement,
                  const StudioCamera& camera) {
  tinygltf::Camera gltf_camera;
  gltf_camera.name = "studio camera";
  gltf_camera.type = "perspective";
  gltf_camera.perspective.yfov = 2.0 * std::atan(0.5 * camera.height / camera.fy);
  gltf_camera.perspective.aspectRatio = (camera.width * camera.fy) / (camera.height * camera.fx);
  gltf_camera.perspective.znear = 0.01;  // 1 cm
  // 1 km: tinygltf writes zfar whatever its value, and 0 (its "infinite") is out of glTF's
  // range (> 0) and makes Blender 3.4 clip everything away.
  gltf_camera.perspective.zfar = 1000.0;
  tinygltf::Value::Object intrinsics;
  for (const auto& [key, value] : {std::pair<const char*, double>{"width", camera.width},
                                   {"height", camera.height},
                                   {"fx", camera.fx},
                                   {"fy", camera.fy},
                                   {"cx", camera.cx},
                                   {"cy", camera.cy},
                                   {"k1", camera.k1},
                                   {"k2", camera.k2},
                                   {"p1", camera.p1},
                                   {"p2", camera.p2},
                                   {"k3", camera.k3}}) {
    intrinsics[key] = tinygltf::Value(value);
  }
  tinygltf::Value::Object extras;
  extras["glovebake_intrinsics"] = tinygltf::Value(intrinsics);
  gltf_camera.extras = tinygltf::Value(extras);
  model.cameras.push_back(gltf_camera);

  const CameraNodeTrs trs = camera_node_trs(placement, camera.world_to_camera);
  tinygltf::Node node;
  node.name = "camera";
  node.camera = static_cast<int>(model.cameras.size() - 1);
  node.translation = {trs.translation_m[0], trs.translation_m[1], trs.translation_m[2]};
  const Eigen::Vector4d& c = trs.rotation_xyzw;
  node.rotation = {c[0], c[1], c[2], c[3]};
  model.nodes.push_back(node);
  model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size() - 1));
}

void write_skin(tinygltf::Model& model, BufferWriter& writer, const RigPlacement& placement,
                int skin_mesh) {
  const HandRig& rig = placement.rig;
  const std::size_t segments = rig.segments.size();
  tinygltf::Skin gltf_skin;
  gltf_skin.name = rig.name.empty() ? "hand" : rig.name;
  std::vector<float> inverse_bind(16 * segments, 0.0f);
  for (std::size_t s = 0; s < segments; ++s) {
    gltf_skin.joints.push_back(static_cast<int>(s));
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();  // inverse of translate(pivot)
    m.topRightCorner<3, 1>() = (-placement.pivot_m(s)).cast<float>();
    std::memcpy(inverse_bind.data() + 16 * s, m.data(), 16 * sizeof(float));  // column-major
  }
  gltf_skin.skeleton = 0;
  gltf_skin.inverseBindMatrices = writer.add_accessor(
      writer.add_view(inverse_bind.data(), inverse_bind.size() * sizeof(float), 0),
      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, segments);
  model.skins.push_back(gltf_skin);

  if (skin_mesh >= 0) {
    tinygltf::Node node;
    node.name = model.meshes[static_cast<std::size_t>(skin_mesh)].name;
    node.mesh = skin_mesh;
    node.skin = 0;
    model.nodes.push_back(node);
    model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size() - 1));
  }
}

}  // namespace glovebake::detail
