// The studio camera file: the documented form read, every check named by its JSON pointer.

#include "importers/read_camera.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

TEST(ReadCamera, ATranslationBeyondAThousandKilometresIsRefused) {
  TempDir dir;
  EXPECT_EQ(error_of(dir, with(kCamera, "[0,0,0.7]", "[0,0,7e306]")).substr(0, 29),
            "/world_to_camera/translation:");
}

}  // namespace
}  // namespace glovebake
