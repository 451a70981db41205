// The studio camera file: the documented form read, every check named by its JSON pointer.

#include "importers/read_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

const std::string kCamera = R"({"format": "glovebake-camera/1", "width": 1920, "height": 1080,
 "fx": 1500.0, "fy": 1500.0, "cx": 967.5, "cy": 535.8,
 "distortion": {"k1": -0.25, "k2": 0.08, "p1": 0.001, "p2": -0.0015, "k3": 0.0},
 "world_to_camera": {"rotation": [[1,0,0],[0,1,0],[0,0,1]], "translation": [0,0,0.7], "unit": "m"}})";

std::string error_of(const TempDir& dir, const std::string& text) {
  std::ofstream(dir / "camera.json") << text;
  try {
    read_camera(dir / "camera.json");
  } catch (const InputError& e) {
    return e.place() + ": " + e.detail();
  }
  return "no error";
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  return text.replace(text.find(from), from.size(), to);
}

TEST(ReadCamera, TheDocumentedFormIsReadInItsUnit) {
  TempDir dir;
  std::ofstream(dir / "camera.json") << kCamera;
  const StudioCamera c = read_camera(dir / "camera.json");
  EXPECT_EQ(c.width, 1920);
  EXPECT_EQ(c.height, 1080);
  EXPECT_DOUBLE_EQ(c.cx, 967.5);
  EXPECT_DOUBLE_EQ(c.k1, -0.25);
  EXPECT_DOUBLE_EQ(c.p2, -0.0015);
  EXPECT_TRUE(c.world_to_camera.translation_mm.isApprox(Eigen::Vector3d(0, 0, 700)));
  EXPECT_TRUE(c.has_distortion());
}

TEST(ReadCamera, BadValuesAreNamedByPointer) {
  TempDir dir;
  EXPECT_EQ(error_of(dir, with(kCamera, "\"fx\": 1500.0", "\"fx\": 0")),
            "/fx: the focal length must be > 0 pixels");
  EXPECT_EQ(error_of(dir, with(kCamera, "\"cx\": 967.5", "\"cx\": 2000")),
            "/cx: the principal point must lie inside the image (0..1920)");
  EXPECT_EQ(error_of(dir, with(kCamera, "\"width\": 1920", "\"width\": 19.5")),
            "/width: expected a whole number of pixels >= 1");
  EXPECT_EQ(
      error_of(dir, with(kCamera, "[[1,0,0],[0,1,0],[0,0,1]]", "[[1,0,0],[0,1,0],[0,0,1.1]]")),
      "/world_to_camera/rotation: the rotation is not orthonormal (to 1e-6)");
  EXPECT_EQ(error_of(dir, with(kCamera, "\"unit\": \"m\"", "\"unit\": \"inch\"")),
            "/world_to_camera/unit: unknown unit \"inch\" (expected mm, cm or m)");
  EXPECT_EQ(error_of(dir, with(kCamera, "\"k3\": 0.0", "\"k4\": 0.0")),
            "/distortion/k4: unknown key \"k4\"");
  EXPECT_EQ(error_of(dir, with(kCamera, "glovebake-camera/1", "glovebake-camera/2")),
            "/format: expected \"glovebake-camera/1\", found \"glovebake-camera/2\"");
}

namespace glovebake {
namespace {

TEST(ReadCamera, ATranslationBeyondAThousandKilometresIsRefused) {
  TempDir dir;
  EXPECT_EQ(error_of(dir, with(kCamera, "[0,0,0.7]", "[0,0,7e306]")).substr(0, 29),
            "/world_to_camera/translation:");
}

}  // namespace
}  // namespace glovebake

// A moving camera: "track" names a rigid-body CSV of the camera's poses (camera → world, the
// camera's own axes), read as world→camera on the take's clock; between rows its centre moves
// in a straight line and it turns by slerp.
const std::string kMovingCamera = R"({"format": "glovebake-camera/1", "width": 1920, "height": 1080,
 "fx": 1500.0, "fy": 1500.0, "cx": 967.5, "cy": 535.8, "track": {"file": "track.csv", "offset_s": 0.5}})";

TEST(ReadCamera, ATrackIsTheCamerasPosesOnTheTakesClock) {
  TempDir dir;
  // At track time 0.5 s the camera is at (0, 0, −700) mm looking down +z; at 1.5 s it is 100 mm
  // to the right, turned 90° about its y axis.
  const double h = std::sqrt(0.5);
  std::ofstream(dir / "track.csv") << "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n"
                                   << "0.5,0,0,-700,1,0,0,0\n"
                                   << "1.5,100,0,-700," << h << ",0," << h << ",0\n";
  std::ofstream(dir / "camera.json") << kMovingCamera;
  const StudioCamera c = read_camera(dir / "camera.json");
  ASSERT_TRUE(c.track.has_value());
  EXPECT_EQ(c.track->source, (dir / "track.csv").string());
  ASSERT_EQ(c.track->times_s.size(), 2u);
  EXPECT_DOUBLE_EQ(c.track->times_s[0], 0.0);  // track time 0.5 s = take time 0 s
  EXPECT_DOUBLE_EQ(c.track->times_s[1], 1.0);
  // The still pose is the first: the world origin 700 mm in front of the camera.
  EXPECT_TRUE(
      c.world_to_camera.apply(Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(0, 0, 700)));

  // Halfway: the centre halfway along, turned 45°.
  const auto mid = camera_pose_at(c, 0.5);
  ASSERT_TRUE(mid.has_value());
  const Eigen::Vector3d centre = -(mid->rotation.conjugate() * mid->translation_mm);
  EXPECT_LT((centre - Eigen::Vector3d(50, 0, -700)).norm(), 1e-9);
  EXPECT_NEAR(mid->rotation.angularDistance(Eigen::Quaterniond::Identity()), M_PI / 4, 1e-12);
  // The ends exactly, and nothing outside the track.
  const auto last = camera_pose_at(c, 1.0);
  ASSERT_TRUE(last.has_value());
  EXPECT_LT((last->apply(Eigen::Vector3d(100, 0, -700))).norm(), 1e-9);  // its own centre
  EXPECT_FALSE(camera_pose_at(c, -0.01).has_value());
  EXPECT_FALSE(camera_pose_at(c, 1.01).has_value());
  // A still camera is where it is at any time.
  std::ofstream(dir / "still.json") << kCamera;
  const StudioCamera still = read_camera(dir / "still.json");
  ASSERT_TRUE(camera_pose_at(still, 1e6).has_value());
}

TEST(ReadCamera, TrackErrorsNameTheFileAndThePlace) {
  TempDir dir;
  std::ofstream(dir / "track.csv") << "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n";
  EXPECT_EQ(error_of(dir, with(kMovingCamera, "\"track\"",
                               "\"world_to_camera\": {\"rotation\": [[1,0,0],[0,1,0],[0,0,1]], "
                               "\"translation\": [0,0,0], \"unit\": \"m\"}, \"track\"")),
            "/track: a moving camera's poses are its track's: drop /world_to_camera");
  EXPECT_EQ(error_of(dir, with(kMovingCamera, "\"offset_s\": 0.5", "\"offset\": 0.5")),
            "/track/offset: unknown key \"offset\"");
  std::ofstream(dir / "track.csv") << "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n"
                                   << "1,,,,,,,\n";
  try {
    std::ofstream(dir / "camera.json") << kMovingCamera;
    read_camera(dir / "camera.json");
    ADD_FAILURE() << "an untracked row was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (dir / "track.csv").string());
    EXPECT_EQ(std::string(e.place()) + ": " + e.detail(),
              "time 1.000000 s: no pose: a camera track needs the camera's pose on every row");
  }
  std::filesystem::remove(dir / "track.csv");
  try {
    read_camera(dir / "camera.json");
    ADD_FAILURE() << "a missing track was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (dir / "track.csv").string());
  }
}

}  // namespace
}  // namespace glovebake
