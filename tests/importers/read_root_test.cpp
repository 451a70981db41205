// The tracked root's own files: rigid-body CSV and the frame transform JSON.

#include "importers/read_root.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

std::filesystem::path write(const TempDir& dir, const std::string& name, const std::string& text) {
  const auto path = dir / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The error's place and detail, or "no error".
std::string error_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.place() + ": " + e.detail();
  }
  return "no error";
}

TEST(ReadRigidBodyCsv, PosesInTheStatedUnitWithUntrackedRows) {
  TempDir dir;
  const auto file = write(dir, "body.csv",
                          "# units: m\r\nTime,X,Y,Z,qw,qx,qy,qz\r\n"
                          "0.0, 0.1, 0.2, 0.3, 1, 0, 0, 0\r\n"
                          "0.01,,,,,,,\r\n"
                          "0.02, 0.1, 0.2, 0.3, 0.7071068, 0, 0, 0.7071068\r\n");
  EXPECT_TRUE(is_rigid_body_csv(file));
  const RootTrack body = read_rigid_body_csv(file, "");
  ASSERT_EQ(body.size(), 3u);
  EXPECT_EQ(body.tracked, (std::vector<char>{1, 0, 1}));
  EXPECT_TRUE(body.motions[0].translation_mm.isApprox(Eigen::Vector3d(100, 200, 300)));
  EXPECT_NEAR(body.motions[2].rotation.norm(), 1.0, 1e-15);
  EXPECT_TRUE((body.motions[2].rotation * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  // Without a units line, --root-units decides; a disagreement between the two is an error.
  const auto bare = write(dir, "bare.csv", "time,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n");
  EXPECT_DOUBLE_EQ(read_rigid_body_csv(bare, "cm").motions[0].translation_mm.x(), 10.0);
  EXPECT_NE(error_of([&] { read_rigid_body_csv(bare, ""); }).find("no unit"), std::string::npos);
  EXPECT_NE(error_of([&] { read_rigid_body_csv(file, "mm"); }).find("--root-units says mm"),
            std::string::npos);
}

TEST(ReadRigidBodyCsv, BadRowsAreNamedByLineAndColumn) {
  TempDir dir;
  const std::string head = "# units: mm\ntime,x,y,z,qw,qx,qy,qz\n";
  const auto error = [&](const std::string& rows) {
    return error_of([&] { read_rigid_body_csv(write(dir, "b.csv", head + rows), ""); });
  };
  EXPECT_EQ(error("0,1,2,3,2,0,0,0\n").substr(0, 17), "line 3, column 5:");  // not unit
  EXPECT_NE(error("0,1,2,3,2,0,0,0\n").find("not unit"), std::string::npos);
  EXPECT_NE(error("0,1,,3,1,0,0,0\n").find("some pose cells are empty"), std::string::npos);
  EXPECT_NE(error("0,1,2,3,1,0,0,0\n0,1,2,3,1,0,0,0\n").find("line 4, column 1: time does not"),
            std::string::npos);
  EXPECT_NE(error("0,1,2,3,1,0,0\n").find("expected 8 cells"), std::string::npos);
  EXPECT_NE(error("0,1,2,x,1,0,0,0\n").find("line 3, column 4"), std::string::npos);
  EXPECT_NE(error_of([&] {
              read_rigid_body_csv(write(dir, "h.csv", "# units: mm\ntime,x,y,z,qx,qy,qz,qw\n"), "");
            }).find("column 5 should be \"qw\""),
            std::string::npos);
  EXPECT_FALSE(is_rigid_body_csv(write(dir, "m.csv", "time,a_x,a_y,a_z\n0,1,2,3\n")));
}

TEST(ReadTransform, MatrixAndRotationTranslationFormsInTheirUnit) {
  TempDir dir;
  const auto matrix = write(dir, "t.json",
                            R"({"format": "glovebake-transform/1", "unit": "m",
                                "matrix": [[0,-1,0,1],[1,0,0,2],[0,0,1,3],[0,0,0,1]]})");
  const RigidMotion t = read_transform(matrix);
  EXPECT_TRUE(t.apply(Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1000, 2001, 3000)));
  const auto quaternion = write(dir, "q.json",
                                R"({"format": "glovebake-transform/1", "unit": "mm",
                                    "rotation": {"w": 0.7071067811865476, "x": 0, "y": 0,
                                                 "z": 0.7071067811865476},
                                    "translation": [1, 2, 3]})");
  EXPECT_TRUE(read_transform(quaternion)
                  .apply(Eigen::Vector3d(1, 0, 0))
                  .isApprox(Eigen::Vector3d(1, 3, 3)));
}

TEST(ReadTransform, ARotationThatIsNotOneIsRefusedByPointer) {
  TempDir dir;
  const auto error = [&](const std::string& body) {
    return error_of([&] {
      read_transform(write(dir, "t.json", R"({"format": "glovebake-transform/1", )" + body + "}"));
    });
  };
  EXPECT_EQ(error(R"("unit": "mm", "rotation": [[1,0,0],[0,1,0],[0,0,2]], "translation": [0,0,0])"),
            "/rotation: the rotation is not orthonormal (to 1e-6)");
  EXPECT_EQ(
      error(R"("unit": "mm", "rotation": [[1,0,0],[0,1,0],[0,0,-1]], "translation": [0,0,0])"),
      "/rotation: the rotation is a reflection (determinant -1)");
  EXPECT_NE(error(R"("unit": "ft", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]])")
                .find("unknown unit"),
            std::string::npos);
  EXPECT_EQ(error(R"("unit": "mm", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]])"),
            "/matrix/3: the last row must be 0, 0, 0, 1 (a rigid transform)");
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

// Positions beyond ±1e9 mm once the file's unit is applied are refused where they are written.
TEST(ReadRigidBodyCsv, TranslationsBeyondAThousandKilometresAreRefused) {
  TempDir dir;
  const std::string what = error_of([&] {
    read_rigid_body_csv(
        write(dir, "far.csv", "# units: m\ntime,x,y,z,qw,qx,qy,qz\n0,1,2e307,3,1,0,0,0\n"), "");
  });
  EXPECT_EQ(what.substr(0, 17), "line 3, column 3:") << what;
  EXPECT_NE(what.find("beyond ±1e9 mm"), std::string::npos) << what;
  const auto transform = write(dir, "t.json", R"({"format": "glovebake-transform/1", "unit": "m",
      "rotation": {"w": 1, "x": 0, "y": 0, "z": 0}, "translation": [1, 2, 1e307]})");
  try {
    read_transform(transform);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "/translation");
    EXPECT_NE(e.detail().find("beyond ±1e9 mm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace glovebake
