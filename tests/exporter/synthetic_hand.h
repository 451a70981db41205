#pragma once
// A small synthetic rig for the exporter tests: palm → index_1 → index_2 → index_3 and
// palm → thumb_1, each with an ellipsoid mesh (icosphere) and 3 markers, rig frame Z-up, mm.
// Two takes with known motions: each child turns about its known joint J relative to its parent
// (M_child = M_parent · T(J) R T(−J)), so the truth is known exactly.

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/hand.h"
#include "core/mesh.h"
#include "core/motion.h"
#include "exporter/estimate_pivots.h"

namespace glovebake::testing {

/// A unique, self-removing folder under the system temp directory.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::random_device device;
    path_ = std::filesystem::temp_directory_path() /
            ("glovebake-" + tag + "-" + std::to_string(device()) + std::to_string(device()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct SyntheticHand {
  HandRig rig;
  std::vector<TriangleMesh> meshes;
  std::vector<PoseTrack> takes;
  std::vector<Eigen::Vector3d> joints_mm;  // per segment; the root's is its centre

  /// The node origins a bake of `takes` would choose (exporter/estimate_pivots.h).
  std::vector<Eigen::Vector3d> pivots_mm() const { return estimate_pivots_mm(rig, takes); }
};

inline TriangleMesh icosphere(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Eigen::Vector3f> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : v) p.normalize();
  // One subdivision: 42 vertices, 80 triangles.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> middle;
  auto mid = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    auto it = middle.find(key);
    if (it != middle.end()) return it->second;
    v.push_back((v[a] + v[b]).normalized());
    const auto index = static_cast<std::uint32_t>(v.size() - 1);
    middle.emplace(key, index);
    return index;
  };
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (const auto& tri : f) {
    const std::uint32_t a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
    faces.push_back({tri[0], a, c});
    faces.push_back({tri[1], b, a});
    faces.push_back({tri[2], c, b});
    faces.push_back({a, b, c});
  }
  TriangleMesh mesh;
  for (const auto& p : v) mesh.positions_mm.push_back(centre + p.cwiseProduct(radii));
  mesh.triangles = faces;
  return mesh;
}

/// A 2×2 24-bit BMP (not PNG/JPEG, so the exporter must re-encode it).
inline void write_bmp(const std::filesystem::path& path) {
  const std::uint8_t pixels[2][8] = {{200, 150, 120, 90, 60, 40, 0, 0},
                                     {30, 80, 160, 250, 240, 230, 0, 0}};  // BGR, row padded to 8
  std::vector<std::uint8_t> b(54, 0);
  auto put32 = [&](std::size_t at, std::uint32_t x) {
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(x >> (8 * i));
  };
  b[0] = 'B';
  b[1] = 'M';
  put32(2, 54 + 16);
  put32(10, 54);
  put32(14, 40);
  put32(18, 2);
  put32(22, 2);
  b[26] = 1;
  b[28] = 24;
  put32(34, 16);
  for (const auto& row : pixels) b.insert(b.end(), row, row + 8);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

inline RigidMotion about(const Eigen::Vector3d& joint, const Eigen::Quaterniond& r) {
  return RigidMotion::about(r, Eigen::Vector3d::Zero(), joint);
}

inline Eigen::Quaterniond turn(double angle, Eigen::Vector3d axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

/// `texture_dir` receives thumb.bmp, the thumb's texture.
inline SyntheticHand make_synthetic_hand(const std::filesystem::path& texture_dir) {
  SyntheticHand hand;
  HandRig& rig = hand.rig;
  rig.name = "synthetic";
  struct Spec {
    const char* name;
    int parent;
    Eigen::Vector3d joint, centre, radii;
  };
  const std::vector<Spec> specs = {
      {"palm", -1, {0, 0, 0}, {0, 0, 0}, {35, 45, 12}},
      {"index_1", 0, {20, 50, 0}, {20, 65, 0}, {9, 15, 8}},
      {"index_2", 1, {20, 80, 0}, {20, 92, 0}, {8, 12, 7}},
      {"index_3", 2, {20, 104, 0}, {20, 112, 0}, {7, 8, 6}},
      {"thumb_1", 0, {-35, 10, 0}, {-50, 25, 0}, {10, 18, 9}},
  };
  for (const Spec& s : specs) {
    Segment segment;
    segment.name = s.name;
    segment.parent = s.parent;
    const Eigen::Vector3d& c = s.centre;
    const Eigen::Vector3d& r = s.radii;
    const std::array<Eigen::Vector3d, 3> markers = {
        c + Eigen::Vector3d(0.9 * r.x(), 0, 0.3 * r.z()),
        c + Eigen::Vector3d(0, 0.5 * r.y(), r.z()),
        c + Eigen::Vector3d(-0.5 * r.x(), -0.5 * r.y(), 0.8 * r.z())};
    for (int m = 0; m < 3; ++m) {
      segment.markers.push_back(static_cast<int>(rig.marker_names.size()));
      rig.marker_names.push_back(std::string(s.name) + "_m" + std::to_string(m));
      rig.reference_mm.push_back(markers[static_cast<std::size_t>(m)]);
    }
    segment.mesh_path = (texture_dir / (std::string(s.name) + ".ply")).string();  // for messages
    rig.segments.push_back(segment);
    hand.joints_mm.push_back(s.joint);
    hand.meshes.push_back(icosphere(c.cast<float>(), r.cast<float>()));
  }

  // palm: normals absent (computed). index_1: normals given. index_3: vertex colours.
  // thumb_1: UVs and a BMP texture.
  TriangleMesh& index_1 = hand.meshes[1];
  for (const auto& p : index_1.positions_mm) {
    const Eigen::Vector3f q =
        (p - specs[1].centre.cast<float>()).cwiseQuotient(specs[1].radii.cast<float>().cwiseAbs2());
    index_1.normals.push_back(q.normalized());
  }
  TriangleMesh& index_3 = hand.meshes[3];
  for (std::size_t i = 0; i < index_3.vertex_count(); ++i) {
    index_3.colors.emplace_back(0.9f, 0.3f + 0.01f * static_cast<float>(i % 50), 0.2f, 1.0f);
  }
  TriangleMesh& thumb = hand.meshes[4];
  for (const auto& p : thumb.positions_mm) {
    const Eigen::Vector3f d = (p - specs[4].centre.cast<float>()).normalized();
    thumb.uvs.emplace_back(0.5f + std::atan2(d.y(), d.x()) / 6.2831853f, 0.5f + 0.5f * d.z());
  }
  write_bmp(texture_dir / "thumb.bmp");
  thumb.texture_path = (texture_dir / "thumb.bmp").string();

  const auto n = rig.segments.size();
  auto add_take = [&](const std::string& name, double fps, std::size_t frames,
                      auto&& local_motion) {
    PoseTrack take;
    take.name = name;
    take.fps = fps;
    take.segment_count = n;
    for (std::size_t f = 0; f < frames; ++f) {
      const double u = frames > 1 ? static_cast<double>(f) / static_cast<double>(frames - 1) : 0;
      std::vector<RigidMotion> world(n);
      for (std::size_t s = 0; s < n; ++s) {
        const RigidMotion local = local_motion(s, u);
        world[s] =
            specs[s].parent < 0 ? local : world[static_cast<std::size_t>(specs[s].parent)] * local;
        take.motions.push_back(world[s]);
      }
    }
    hand.takes.push_back(take);
  };
  const double pi = std::acos(-1.0);
  // "grip": everything moves; index_3 turns 6.5 rad (> 2π) to exercise quaternion continuity;
  // index_1 turns about a wandering axis (a ball joint).
  add_take("grip", 30.0, 31, [&](std::size_t s, double u) {
    switch (s) {
      case 0: {
        RigidMotion m =
            about(Eigen::Vector3d::Zero(), turn(0.4 * std::sin(2 * pi * u), {0.3, 0.2, 1}));
        m.translation_mm += Eigen::Vector3d(5 * std::sin(pi * u), 30 * u, -4 * u);
        return m;
      }
      case 1:
        return about(specs[1].joint, turn(1.2 * u + 0.3 * std::sin(3 * pi * u),
                                          {1, 0.6 * std::sin(2 * pi * u), 0.2 + 0.5 * u}));
      case 2:
        return about(specs[2].joint, turn(1.5 * u, {1, 0, 0}));
      case 3:
        return about(specs[3].joint, turn(6.5 * u, {1, 0.1, 0}));
      default:
        return about(specs[4].joint, turn(0.8 * std::sin(pi * u), {0, 1, 1}));
    }
  });
  // "point": the palm, the thumb and index_3 stay at rest, index_2 holds a fixed bend.
  add_take("point", 25.0, 11, [&](std::size_t s, double u) {
    switch (s) {
      case 1:
        return about(specs[1].joint, turn(-0.6 * u, {1, 0, 0}));
      case 2:
        return about(specs[2].joint, turn(0.5, {1, 0, 0}));
      default:
        return RigidMotion{};
    }
  });
  return hand;
}

}  // namespace glovebake::testing
