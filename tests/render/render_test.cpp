// The renderer against known answers: a box seen by a known camera covers exactly the pixels
// its projection covers (edge pixels by their covered area), its depth is the face's distance,
// its normal faces the camera, its motion vectors are the projected motion, its Cryptomatte ID
// decodes to its name through the EXR's manifest; the lens model is OpenCV's formula.

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/cryptomatte.h"
#include "render/lens.h"
#include "render/render_frame.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using Point = Eigen::Vector2d;

// An axis-aligned box [lo, hi] (mm) as a closed triangle mesh without normals.
TriangleMesh box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions_mm.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                                i & 4 ? hi.z() : lo.z());
  const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

// A 320 × 240 pinhole at the origin looking down +z (camera axes = world axes).
StudioCamera pinhole() {
  StudioCamera c;
  c.width = 320, c.height = 240;
  c.fx = 300, c.fy = 300, c.cx = 159.5, c.cy = 119.5;
  return c;
}

// --- the expected coverage: the convex hull of the projected corners, clipped per pixel ---

double cross(const Point& o, const Point& a, const Point& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}
std::vector<Point> convex_hull(std::vector<Point> p) {  // counter-clockwise, monotone chain
  std::sort(p.begin(), p.end(), [](const Point& a, const Point& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Point> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}
// The polygon clipped to x·sign ≤ limit·sign along `axis` (Sutherland–Hodgman, one edge).
std::vector<Point> clip(const std::vector<Point>& poly, int axis, double limit, double sign) {
  std::vector<Point> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    const bool a_in = sign * a[axis] <= sign * limit, b_in = sign * b[axis] <= sign * limit;
    if (a_in) out.push_back(a);
    if (a_in != b_in) out.push_back(a + (b - a) * ((limit - a[axis]) / (b[axis] - a[axis])));
  }
  return out;
}
double area(const std::vector<Point>& poly) {
  double twice = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return std::abs(twice) / 2;
}
double pixel_coverage(const std::vector<Point>& hull, int x, int y) {
  std::vector<Point> p = clip(hull, 0, x + 0.5, 1);
  p = clip(p, 0, x - 0.5, -1);
  p = clip(p, 1, y + 0.5, 1);
  p = clip(p, 1, y - 0.5, -1);
  return p.size() < 3 ? 0.0 : area(p);
}

// 130 × 75 mm, its front face 400 mm from the pinhole: about 97 × 56 pixels.
TriangleMesh test_box() { return box({-60, -45, 400}, {70, 30, 420}); }

HandScene box_scene(const StudioCamera& camera, int spp) {
  HandScene scene;
  scene.meshes = {test_box()};
  scene.segment_names = {"box"};
  scene.camera = camera;
  scene.settings.samples_per_pixel = spp;
  return scene;
}

TEST(RenderTest, ABoxCoversExactlyThePixelsOfItsProjection) {
  const StudioCamera camera = pinhole();
  const HandRenderer renderer(box_scene(camera, 256));
  const std::vector<RigidMotion> rest(1);
  const RenderedFrame frame = renderer.render({{}, rest, {}});
  std::vector<Point> corners;
  for (const auto& p : test_box().positions_mm)
    corners.push_back(*lens::project_world(camera, p.cast<double>()));
  const std::vector<Point> hull = convex_hull(corners);
  int inside = 0, edge = 0;
  double edge_error = 0, worst = 0, alpha_sum = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const double expected = pixel_coverage(hull, x, y);
      const RenderedFrame::Pixel* p = frame.at(x, y);
      const double alpha = p ? p->rgba[3] : 0.0;
      alpha_sum += alpha;
      if (expected == 1.0 || expected == 0.0) {
        ASSERT_EQ(alpha, expected) << "pixel " << x << ", " << y;  // exactly: all or no samples
        inside += expected == 1.0;
      } else {
        ++edge;
        edge_error += std::abs(alpha - expected);
        worst = std::max(worst, std::abs(alpha - expected));
      }
    }
  }
  EXPECT_GT(inside, 4500);
  EXPECT_GT(edge, 250);
  EXPECT_LT(edge_error / edge, 0.02);  // 16 × 16 jittered samples per pixel
  EXPECT_LT(worst, 0.13);
  EXPECT_NEAR(alpha_sum, area(hull), 0.002 * area(hull));
}

TEST(RenderTest, DepthNormalAndIdsOfTheFrontFace) {
  const StudioCamera camera = pinhole();
  const HandRenderer renderer(box_scene(camera, 16));
  const std::vector<RigidMotion> rest(1);
  const RenderedFrame frame = renderer.render({{}, rest, {}});
  const RenderedFrame::Pixel* centre = frame.at(167, 116);  // inside the front face z = 400
  ASSERT_NE(centre, nullptr);
  EXPECT_FLOAT_EQ(centre->depth_m, 0.4f);
  EXPECT_FLOAT_EQ(centre->normal[0], 0.0f);
  EXPECT_FLOAT_EQ(centre->normal[1], 0.0f);
  EXPECT_FLOAT_EQ(centre->normal[2], -1.0f);
  EXPECT_EQ(centre->crypto[0], cryptomatte_id("box"));
  EXPECT_EQ(centre->crypto[1], 1.0f);
  EXPECT_EQ(centre->crypto[2], 0.0f);  // no second ID
  EXPECT_EQ(centre->crypto[3], 0.0f);
  const RenderedFrame::Pixel* empty = frame.at(frame.x0, frame.y0);  // the window's corner
  ASSERT_NE(empty, nullptr);
  EXPECT_EQ(empty->depth_m, std::numeric_limits<float>::infinity());
  EXPECT_EQ(empty->rgba[3], 0.0f);
}

TEST(RenderTest, MotionVectorsAreTheProjectedMotionInPixels) {
  const StudioCamera camera = pinhole();
  const HandRenderer renderer(box_scene(camera, 16));
  const std::vector<RigidMotion> rest(1);
  std::vector<RigidMotion> next(1), previous(1);
  next[0].translation_mm = {10, 0, 0};     // 10 mm right at 400 mm: 300 · 10 / 400 = 7.5 px
  previous[0].translation_mm = {0, 8, 0};  // 8 mm down (+y): 6 px down, v up: -6
  const RenderedFrame frame = renderer.render({previous, rest, next});
  const RenderedFrame::Pixel* p = frame.at(167, 116);
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(p->forward[0], 7.5, 1e-3);
  EXPECT_NEAR(p->forward[1], 0.0, 1e-3);
  EXPECT_NEAR(p->backward[0], 0.0, 1e-3);
  EXPECT_NEAR(p->backward[1], -6.0, 1e-3);
}

// OpenCV's projection as its documentation writes it, independently of render/lens.h.
Point opencv_pixel(const StudioCamera& c, const Eigen::Vector3d& X) {
  const double x = X.x() / X.z(), y = X.y() / X.z(), r2 = x * x + y * y;
  const double radial = 1 + c.k1 * r2 + c.k2 * r2 * r2 + c.k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
  return {c.fx * xd + c.cx, c.fy * yd + c.cy};
}

StudioCamera distorted() {
  StudioCamera c = pinhole();
  c.k1 = -0.25, c.k2 = 0.08, c.p1 = 0.001, c.p2 = -0.0015, c.k3 = 0.01;
  c.world_to_camera.rotation = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 2, 0).normalized());
  c.world_to_camera.translation_mm = {5, -3, 20};
  return c;
}

TEST(LensTest, ProjectionIsOpenCVsFormulaAndThePixelRayItsInverse) {
  const StudioCamera c = distorted();
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(60, -40, 500), Eigen::Vector3d(-150, 90, 420),
                                   Eigen::Vector3d(0, 0, 300), Eigen::Vector3d(170, 120, 450)}) {
    SCOPED_TRACE(X.transpose());
    const Point expected = opencv_pixel(c, c.world_to_camera.apply(X));
    const auto got = lens::project_world(c, X);
    ASSERT_TRUE(got);
    EXPECT_NEAR(got->x(), expected.x(), 1e-9);
    EXPECT_NEAR(got->y(), expected.y(), 1e-9);
    const auto ray = lens::pixel_direction(c, expected.x(), expected.y());
    ASSERT_TRUE(ray);
    const Eigen::Vector3d x_cam = c.world_to_camera.apply(X);
    EXPECT_NEAR(ray->x(), x_cam.x() / x_cam.z(), 1e-10);
    EXPECT_NEAR(ray->y(), x_cam.y() / x_cam.z(), 1e-10);
  }
  EXPECT_FALSE(lens::project_world(c, Eigen::Vector3d(0, 0, -100)));  // behind the camera
}

// The renderer inverts the lens once per pixel corner and interpolates a sample's ray between
// its pixel's four corners: over the whole image within 5e-5 pixels of the sample's own Newton
// inversion for the sample hand's camera (1500 px focal length: about what a float ray
// direction resolves there), and within 1e-3 pixels for a strongly distorting lens (k1 = −0.25)
// at a 300 px focal length, whose pixels span five times the angle.
TEST(LensTest, PixelCornersInterpolateTheInverseToAThousandthOfAPixel) {
  StudioCamera sample_camera;
  sample_camera.width = 1920, sample_camera.height = 1080;
  sample_camera.fx = sample_camera.fy = 1500, sample_camera.cx = 959.5, sample_camera.cy = 539.5;
  sample_camera.k1 = -0.05, sample_camera.k2 = 0.01;
  for (const auto& [c, bound_px] : {std::pair{distorted(), 1e-3}, std::pair{sample_camera, 5e-5}}) {
    lens::PixelCorners corners(c);
    corners.build_rows(c, 0, corners.rows());
    double worst_px = 0;
    std::size_t checked = 0;
    std::uint64_t h = 12345;
    const auto next = [&h] {
      h = h * 6364136223846793005ULL + 1442695040888963407ULL;
      return double(h >> 11) / double(1ULL << 53);
    };
    for (int k = 0; k < 20000; ++k) {
      const int x = int(next() * c.width), y = int(next() * c.height);
      const double ox = next(), oy = next();
      const auto exact = lens::pixel_direction(c, x - 0.5 + ox, y - 0.5 + oy);
      const auto fast = corners.direction(x, y, ox, oy);
      ASSERT_EQ(exact.has_value(), fast.has_value()) << x << " " << y;
      if (!exact) continue;
      // In pixels: the two rays' distorted images differ by this much.
      const Eigen::Vector2d a = lens::distort(c, *exact), b = lens::distort(c, *fast);
      worst_px = std::max(worst_px,
                          std::max(std::abs(a.x() - b.x()) * c.fx, std::abs(a.y() - b.y()) * c.fy));
      ++checked;
    }
    EXPECT_GT(checked, 19000u);
    EXPECT_LT(worst_px, bound_px) << c.width << "x" << c.height;
    std::cout << c.width << "x" << c.height << " k1 " << c.k1 << ": worst " << worst_px
              << " px over " << checked << " samples\n";
  }
}

// A UV sphere of `radius` mm around `centre`, with its unit normals: a smooth surface.
TriangleMesh sphere(const Eigen::Vector3f& centre, float radius) {
  TriangleMesh m;
  constexpr int kRings = 48, kSlices = 96;
  for (int i = 0; i <= kRings; ++i) {
    const double theta = M_PI * i / kRings;
    for (int j = 0; j < kSlices; ++j) {
      const double phi = 2 * M_PI * j / kSlices;
      const Eigen::Vector3f n(float(std::sin(theta) * std::cos(phi)),
                              float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
      m.positions_mm.push_back(centre + radius * n);
      m.normals.push_back(n);
    }
  }
  const auto at = [](int i, int j) { return std::uint32_t(i * kSlices + (j % kSlices)); };
  for (int i = 0; i < kRings; ++i) {
    for (int j = 0; j < kSlices; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return m;
}

TEST(RenderTest, AdaptiveSamplingGivesTheUniformSamplesPasses) {
  // A smooth sphere in front of the box's edge and corner (two IDs, creases, a silhouette over
  // another surface), through a distorting lens: every pass of the adaptive frame against
  // every sample everywhere.
  HandScene scene = box_scene(distorted(), 16);
  scene.meshes.push_back(sphere({55, 25, 370}, 22));
  scene.segment_names.push_back("sphere");
  const std::vector<RigidMotion> rest(2);
  std::vector<RigidMotion> next = rest;
  next[1].translation_mm = {3, -2, 1};
  const RenderedFrame adaptive = HandRenderer(scene).render({{}, rest, next});
  scene.settings.adaptive = false;
  const RenderedFrame uniform = HandRenderer(scene).render({{}, rest, next});
  ASSERT_EQ(adaptive.pixels.size(), uniform.pixels.size());
  ASSERT_EQ(adaptive.x0, uniform.x0);
  ASSERT_EQ(adaptive.y0, uniform.y0);
  std::size_t covered = 0, alpha_changed = 0, id_changed = 0;
  double alpha_error = 0, worst_color = 0, worst_depth_mm = 0, worst_motion_px = 0;
  for (std::size_t i = 0; i < uniform.pixels.size(); ++i) {
    const RenderedFrame::Pixel& a = adaptive.pixels[i];
    const RenderedFrame::Pixel& u = uniform.pixels[i];
    if (u.rgba[3] == 0 && a.rgba[3] == 0) continue;
    ++covered;
    alpha_error += std::abs(a.rgba[3] - u.rgba[3]);
    alpha_changed += a.rgba[3] != u.rgba[3];
    id_changed += a.crypto[0] != u.crypto[0];
    if (u.rgba[3] < 1 || a.rgba[3] < 1) continue;  // an edge: sampled the same way
    for (int c = 0; c < 3; ++c)
      worst_color = std::max(worst_color, double(std::abs(a.rgba[c] - u.rgba[c])));
    worst_depth_mm = std::max(worst_depth_mm, 1000.0 * std::abs(a.depth_m - u.depth_m));
    worst_motion_px =
        std::max(worst_motion_px,
                 double(std::hypot(a.forward[0] - u.forward[0], a.forward[1] - u.forward[1])));
  }
  std::cout << covered << " pixels covered: alpha differs in " << alpha_changed << " (mean "
            << alpha_error / double(covered) << "), the first ID in " << id_changed
            << "; inside: colour " << worst_color << ", depth " << worst_depth_mm << " mm, motion "
            << worst_motion_px << " px; rays " << adaptive.rays << " against " << uniform.rays
            << "\n";
  EXPECT_GT(covered, 5000u);
  // Coverage and IDs: the same samples wherever they can change.
  EXPECT_EQ(alpha_changed, 0u);
  EXPECT_EQ(id_changed, 0u);
  // Inside a segment the centre ray stands for the pixel: its shading within a pixel's change of
  // angle, its depth within the pixel's depth step (the nearest sample's against the centre's),
  // its motion the same point's.
  EXPECT_LT(worst_color, 0.01);
  EXPECT_LT(worst_depth_mm, 2.0);
  EXPECT_LT(worst_motion_px, 0.05);
  EXPECT_LT(adaptive.rays, uniform.rays / 4);
}

TEST(RenderTest, ThroughALensEverySampleProjectsBackToItsPixel) {
  // A still frame's motion to an identical next pose is the projection of the traced point
  // minus the sample's own position: zero when the rays and the projection agree.
  StudioCamera c = distorted();
  HandScene scene = box_scene(c, 16);
  const HandRenderer renderer(scene);
  const std::vector<RigidMotion> rest(1);
  const RenderedFrame frame = renderer.render({rest, rest, rest});
  int hits = 0;
  for (const RenderedFrame::Pixel& p : frame.pixels) {
    if (p.rgba[3] == 0) continue;
    ++hits;
    ASSERT_NEAR(p.forward[0], 0.0, 1e-3);
    ASSERT_NEAR(p.forward[1], 0.0, 1e-3);
  }
  EXPECT_GT(hits, 4000);
}

TEST(CryptomatteTest, IdsAreTheStandardsMurmurHashFloats) {
  EXPECT_EQ(murmur3_32(""), 0u);
  EXPECT_EQ(murmur3_32("hello"), 0x248bfa47u);
  EXPECT_EQ(murmur3_32("The quick brown fox jumps over the lazy dog"), 0x2e4ff723u);
  // The manifest of the specification's example (Cryptomatte 1.1.0).
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatte_id("bunny")), 0x13851a76u);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatte_id("default")), 0x42c9679fu);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatte_id("bunny_porcelain_mat")), 0xb24b26d4u);
  for (const char* name : {"forearm", "palm", "thumb_dist", "a", "", "little_dist"})
    EXPECT_TRUE(std::isfinite(cryptomatte_id(name)) && std::isnormal(cryptomatte_id(name))) << name;
}

// The EXR as a compositor reads it: channels, types, header, the ID through the manifest.
TEST(RenderTest, TheExrCarriesEveryPassAndTheManifest) {
  testing::TempDir dir;
  const StudioCamera camera = pinhole();
  const HandRenderer renderer(box_scene(camera, 16));
  const std::vector<RigidMotion> rest(1);
  const RenderedFrame frame = renderer.render({{}, rest, {}});
  ExrFrameInfo info;
  info.take = "boxes";
  info.frame = 7;
  info.fps = 120;
  info.time_s = 7.0 / 120;
  info.samples_per_pixel = 16;
  info.segment_names = {"box"};
  info.camera = camera;
  const auto path = dir / "boxes.0007.exr";
  const std::size_t bytes = write_frame_exr(path, frame, info);
  EXPECT_EQ(bytes, std::filesystem::file_size(path));

  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.width, 320);
  EXPECT_EQ(spec.height, 240);
  EXPECT_EQ(spec.full_width, 320);
  std::map<std::string, OIIO::TypeDesc> types;
  for (int c = 0; c < spec.nchannels; ++c)
    types[spec.channelnames[std::size_t(c)]] = spec.channelformat(c);
  for (const char* half : {"R", "G", "B", "A", "N.x", "N.y", "N.z"})
    EXPECT_EQ(types[half], OIIO::TypeDesc::HALF) << half;
  for (const char* f : {"Z", "forward.u", "forward.v", "backward.u", "backward.v",
                        "CryptoSegment00.R", "CryptoSegment00.G", "CryptoSegment00.B",
                        "CryptoSegment00.A", "CryptoSegment01.R", "CryptoSegment02.A"})
    EXPECT_EQ(types[f], OIIO::TypeDesc::FLOAT) << f;
  EXPECT_EQ(spec.nchannels, 24);
  const std::string key = cryptomatte_header("CryptoSegment", info.segment_names).key;
  EXPECT_EQ(spec.get_string_attribute("cryptomatte/" + key + "/name"), "CryptoSegment");
  EXPECT_EQ(spec.get_string_attribute("cryptomatte/" + key + "/hash"), "MurmurHash3_32");
  EXPECT_EQ(spec.get_string_attribute("cryptomatte/" + key + "/conversion"), "uint32_to_float32");
  const auto manifest =
      nlohmann::json::parse(spec.get_string_attribute("cryptomatte/" + key + "/manifest"));
  EXPECT_EQ(spec.get_int_attribute("glovebake/frame"), 7);
  EXPECT_EQ(spec.get_string_attribute("glovebake/take"), "boxes");
  EXPECT_EQ(spec.get_string_attribute("compression"), "zip");

  std::vector<float> pixels(std::size_t(spec.width) * std::size_t(spec.height) *
                            std::size_t(spec.nchannels));
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
  const auto channel = [&](const std::string& name) {
    return int(std::find(spec.channelnames.begin(), spec.channelnames.end(), name) -
               spec.channelnames.begin());
  };
  const auto value = [&](int x, int y, const std::string& name) {
    return pixels[(std::size_t(y) * std::size_t(spec.width) + std::size_t(x)) *
                      std::size_t(spec.nchannels) +
                  std::size_t(channel(name))];
  };
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x",
                std::bit_cast<std::uint32_t>(value(167, 116, "CryptoSegment00.R")));
  std::string decoded;
  for (const auto& [name, id] : manifest.items())
    if (id == hex) decoded = name;
  EXPECT_EQ(decoded, "box");
  EXPECT_EQ(value(167, 116, "CryptoSegment00.G"), 1.0f);
  EXPECT_EQ(value(167, 116, "Z"), 0.4f);
  EXPECT_EQ(value(167, 116, "A"), 1.0f);
  EXPECT_EQ(value(0, 0, "Z"), std::numeric_limits<float>::infinity());  // outside the window
  EXPECT_EQ(value(0, 0, "A"), 0.0f);
  EXPECT_EQ(value(0, 0, "CryptoSegment00.R"), 0.0f);
}

}  // namespace
}  // namespace glovebake
