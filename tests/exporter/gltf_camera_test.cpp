// The studio camera in the glTF file: a scene-root camera node whose perspective projection
// puts every world point on the pixel OpenCV's model does (principal point at the centre, no
// distortion: what glTF can carry), and the intrinsics kept in extras.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "exporter/write_gltf.h"
#include "tests/exporter/synthetic_hand.h"

namespace glovebake {
namespace {

using testing::make_synthetic_hand;
using testing::TempDir;

StudioCamera studio_camera() {
  StudioCamera c;
  c.width = 1920;
  c.height = 1080;
  c.fx = 1500.0;
  c.fy = 1480.0;  // non-square pixels: the aspect ratio must account for them
  c.cx = 960.0;
  c.cy = 540.0;
  c.k1 = -0.25;
  // Looking at the hand from 700 mm, tilted and turned.
  c.world_to_camera.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 0.3, -0.2).normalized()));
  c.world_to_camera.translation_mm = Eigen::Vector3d(30, -20, 700);
  return c;
}

// The node's TRS as a matrix (glTF: T · R).
Eigen::Matrix4d node_matrix(const nlohmann::json& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const auto& r = node.at("rotation");
  m.topLeftCorner<3, 3>() = Eigen::Quaterniond(r[3].get<double>(), r[0].get<double>(),
                                               r[1].get<double>(), r[2].get<double>())
                                .toRotationMatrix();
  const auto& t = node.at("translation");
  m.topRightCorner<3, 1>() =
      Eigen::Vector3d(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
  return m;
}

TEST(GltfCamera, TheCameraNodeProjectsWorldPointsOntoOpenCvsPixels) {
  TempDir dir("gltf-camera");
  const testing::SyntheticHand hand = make_synthetic_hand(dir.path());
  GltfOptions options;
  options.camera = studio_camera();
  write_gltf(dir / "hand.gltf", hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), options);
  const nlohmann::json gltf = nlohmann::json::parse(std::ifstream(dir / "hand.gltf"));

  ASSERT_EQ(gltf.at("cameras").size(), 1u);
  const nlohmann::json& camera = gltf["cameras"][0];
  EXPECT_EQ(camera["type"], "perspective");
  const double yfov = camera["perspective"]["yfov"], aspect = camera["perspective"]["aspectRatio"];
  EXPECT_NEAR(yfov, 2 * std::atan(540.0 / 1480.0), 1e-12);
  EXPECT_NEAR(camera["extras"]["glovebake_intrinsics"]["k1"].get<double>(), -0.25, 1e-12);
  int node = -1;
  for (std::size_t i = 0; i < gltf["nodes"].size(); ++i)
    if (gltf["nodes"][i].value("camera", -1) == 0) node = int(i);
  ASSERT_GE(node, 0);
  EXPECT_EQ(gltf["nodes"][node]["name"], "camera");
  const auto& roots = gltf["scenes"][0]["nodes"];
  EXPECT_NE(std::find(roots.begin(), roots.end(), node), roots.end());  // a scene root

  // glTF: view = node⁻¹ · C (rig mm → glTF m), then the perspective projection to NDC and
  // pixels; OpenCV: K · (R x + t).
  const StudioCamera cv = studio_camera();
  const Eigen::Matrix4d view =
      node_matrix(gltf["nodes"][node]).inverse() * rig_to_gltf(GltfOptions::UpAxis::z_up);
  for (const Eigen::Vector3d& x_mm :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(60, 120, 15), Eigen::Vector3d(-80, 40, -30)}) {
    const Eigen::Vector3d c = cv.world_to_camera.apply(x_mm);
    const Eigen::Vector2d opencv(cv.fx * c.x() / c.z() + cv.cx, cv.fy * c.y() / c.z() + cv.cy);
    const Eigen::Vector3d e = (view * x_mm.homogeneous()).head<3>();  // glTF eye space, −Z ahead
    ASSERT_LT(e.z(), 0.0);
    const double ndc_x = e.x() / (-e.z() * aspect * std::tan(yfov / 2));
    const double ndc_y = e.y() / (-e.z() * std::tan(yfov / 2));
    const Eigen::Vector2d gl((ndc_x + 1) / 2 * cv.width, (1 - ndc_y) / 2 * cv.height);
    EXPECT_LT((gl - opencv).norm(), 1e-6) << x_mm.transpose();
  }
}

TEST(GltfCamera, NoCameraWithoutOne) {
  TempDir dir("gltf-camera");
  const testing::SyntheticHand hand = make_synthetic_hand(dir.path());
  write_gltf(dir / "hand.gltf", hand.rig, hand.meshes, hand.takes, hand.pivots_mm(), {});
  const nlohmann::json gltf = nlohmann::json::parse(std::ifstream(dir / "hand.gltf"));
  EXPECT_FALSE(gltf.contains("cameras"));
}

}  // namespace
}  // namespace glovebake
