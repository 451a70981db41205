// The ray tracer of libglovebake_render.so: Embree, one instanced scene per segment mesh, moved
// per frame by the segments' world motions; primary rays through the studio camera's lens
// model, only inside the hand's screen bounds, on every core.

#include <embree3/rtcore.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "render/lens.h"
#include "render/render_frame.h"
#include "render/render_module_api.h"

namespace glovebake {
namespace {

struct SegmentGeometry {
  std::vector<Eigen::Vector3d> positions_mm;  // rest (rig frame)
  std::vector<Eigen::Vector3d> normals;       // rest, empty: flat shading
  std::vector<std::array<std::uint32_t, 3>> triangles;
  RTCScene scene = nullptr;
  RTCGeometry instance = nullptr;
};

struct Tracer {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<SegmentGeometry> segments;
  std::vector<float> crypto_ids;
  StudioCamera camera;
  RenderSettings settings;
  lens::PixelCorners corners;  // a distorting lens inverted at every pixel corner, once

  ~Tracer() {
    for (SegmentGeometry& s : segments) {
      if (s.instance) rtcReleaseGeometry(s.instance);
      if (s.scene) rtcReleaseScene(s.scene);
    }
    if (top) rtcReleaseScene(top);
    if (device) rtcReleaseDevice(device);
  }
};

std::string device_problem(RTCDevice device, const char* what) {
  const RTCError code = rtcGetDeviceError(device);
  return std::string("Embree: ") + what + " failed (error " + std::to_string(int(code)) + ")";
}

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser: a deterministic hash
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double unit(std::uint64_t h) { return double(h >> 11) * 0x1.0p-53; }

// The sub-pixel positions of one pixel's samples, in [0, 1)²: a jittered n × n grid when the
// count is a square, else n-rooks; the same for a pixel in every frame (deterministic). Each
// sample's jitter is its own hash of (pixel, sample), not a chain through the previous one, so
// the samples are computed side by side.
void sample_positions(int spp, std::uint64_t pixel, std::vector<Eigen::Vector2d>& out) {
  out.resize(std::size_t(spp));
  const int n = int(std::lround(std::sqrt(double(spp))));
  const std::uint64_t seed = mix(pixel * 0x100000001b3ull + 17);
  const auto jitter = [seed](int k, int axis) {
    return unit(mix(seed + 2 * std::uint64_t(k) + std::uint64_t(axis)));
  };
  if (n * n == spp) {
    const double cell = 1.0 / n;
    for (int k = 0; k < spp; ++k)
      out[std::size_t(k)] = {(k % n + jitter(k, 0)) * cell, (k / n + jitter(k, 1)) * cell};
    return;
  }
  std::vector<int> rows(static_cast<std::size_t>(spp));
  for (int k = 0; k < spp; ++k) rows[std::size_t(k)] = k;
  std::uint64_t h = seed;
  for (int k = spp - 1; k > 0; --k)
    std::swap(rows[std::size_t(k)], rows[std::size_t(mix(h = mix(h)) % std::uint64_t(k + 1))]);
  const double cell = 1.0 / spp;
  for (int k = 0; k < spp; ++k)
    out[std::size_t(k)] = {(k + jitter(k, 0)) * cell, (rows[std::size_t(k)] + jitter(k, 1)) * cell};
}

// The pixels the hand can cover: the pinhole bounds of every posed vertex (exact for
// triangles, which project to triangles before distortion), their outline distorted, 2 pixels
// of margin. The whole image when a vertex is not in front of the camera.
struct Window {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0, x1) × [y0, y1)
};
Window hand_window(const Tracer& t, std::span<const RigidMotion> world) {
  const StudioCamera& c = t.camera;
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  bool any = false;
  for (std::size_t s = 0; s < t.segments.size(); ++s) {
    for (const Eigen::Vector3d& p : t.segments[s].positions_mm) {
      const Eigen::Vector3d x = c.world_to_camera.apply(world[s].apply(p));
      if (!(x.z() > 1e-6)) return {0, 0, c.width, c.height};
      lo_x = std::min(lo_x, x.x() / x.z()), hi_x = std::max(hi_x, x.x() / x.z());
      lo_y = std::min(lo_y, x.y() / x.z()), hi_y = std::max(hi_y, x.y() / x.z());
      any = true;
    }
  }
  if (!any) return {};
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  constexpr int kSteps = 256;
  for (int k = 0; k <= kSteps; ++k) {
    const double a = double(k) / kSteps;
    for (const Eigen::Vector2d& q : {Eigen::Vector2d(lo_x + a * (hi_x - lo_x), lo_y),
                                     Eigen::Vector2d(lo_x + a * (hi_x - lo_x), hi_y),
                                     Eigen::Vector2d(lo_x, lo_y + a * (hi_y - lo_y)),
                                     Eigen::Vector2d(hi_x, lo_y + a * (hi_y - lo_y))}) {
      const Eigen::Vector2d d = lens::distort(c, q);
      const double u = c.fx * d.x() + c.cx, v = c.fy * d.y() + c.cy;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    if (!c.has_distortion() && k == 0) k = kSteps - 1;  // the corners are enough
  }
  const auto clamp = [](double value, int hi) { return int(std::clamp(value, 0.0, double(hi))); };
  Window w{clamp(std::floor(u0 + 0.5) - 2, c.width), clamp(std::floor(v0 + 0.5) - 2, c.height),
           clamp(std::floor(u1 + 0.5) + 3, c.width), clamp(std::floor(v1 + 0.5) + 3, c.height)};
  if (w.x1 <= w.x0 || w.y1 <= w.y0) return {};
  return w;
}

// One ray's surface: which segment, where on its rest mesh, and how it is seen.
struct Surface {
  int segment = -1;  // -1: no surface
  double depth_mm = 0;
  Eigen::Vector3d rest_mm = Eigen::Vector3d::Zero();  // the point on the rest mesh
  Eigen::Vector3f normal_cam = Eigen::Vector3f::Zero();
  float shade = 0;
};

// A pixel's samples on one segment: how many (its Cryptomatte coverage), and the means of their
// surface points (rest frame) and sample positions, whose projections at the neighbouring
// frames are the motion vectors. A segment moves rigidly, so projecting the mean point instead
// of every sample's differs only by the projection's curvature across a pixel's footprint
// (far below 1e-3 pixels), at two projections per segment and pixel instead of per sample.
struct SegmentSamples {
  int segment;
  int count;
  Eigen::Vector3d rest_sum;
  Eigen::Vector2d uv_sum;
};

// Where a pixel's 3 × 3 neighbourhood of centre rays disagrees, the pixel is sampled in full:
// another segment or none (coverage and Cryptomatte change inside it), a depth step (an edge of
// the segment over itself) or a crease (shading changes). Elsewhere its passes are those of
// its centre ray: alpha 1, one ID, and depth, normal, shading and motion that do not change
// inside the pixel.
constexpr double kDepthStep = 0.02;   // of the depth, between neighbouring centres
constexpr float kCreaseCos = 0.985f;  // normals more than 10° apart
constexpr unsigned kPacket = 16;      // rays per Embree packet

// One frame's tracing: the scene posed, its per-segment transforms to the camera.
class FrameTracer {
 public:
  FrameTracer(const Tracer& t, const FramePoses& poses, const Window& w)
      : t_(t), c_(t.camera), poses_(poses), w_(w) {
    R_ = c_.world_to_camera.rotation.toRotationMatrix();
    origin_ = -(R_.transpose() * c_.world_to_camera.translation_mm);
    current_ = to_camera(poses.current);
    next_ = to_camera(poses.next);
    previous_ = to_camera(poses.previous);
    if (t.settings.adaptive) probes_.resize(std::size_t(w.x1 - w.x0) * std::size_t(w.y1 - w.y0));
  }

  // The centre rays of rows worker, worker + workers, ... (none without adaptive sampling).
  std::size_t probe_rows(unsigned worker, unsigned workers) {
    std::size_t rays = 0;
    if (!t_.settings.adaptive) return rays;
    for (int y = w_.y0 + int(worker); y < w_.y1; y += int(workers)) {
      for (int x0 = w_.x0; x0 < w_.x1; x0 += int(kPacket)) {
        const int lanes = std::min(int(kPacket), w_.x1 - x0);
        Surface surfaces[kPacket];
        rays += trace(lanes, surfaces, [&](int lane) {
          if (!t_.corners.empty())
            if (auto d = t_.corners.direction(x0 + lane, y, 0.5, 0.5)) return d;
          return lens::pixel_direction(c_, x0 + lane, y);
        });
        for (int lane = 0; lane < lanes; ++lane) probe(x0 + lane, y) = surfaces[lane];
      }
    }
    return rays;
  }

  // The pixels of rows worker, worker + workers, ..., after every row's centre rays.
  std::size_t shade_rows(unsigned worker, unsigned workers, RenderedFrame& out) const {
    Scratch scratch;
    std::size_t rays = 0;
    for (int y = w_.y0 + int(worker); y < w_.y1; y += int(workers)) {
      for (int x = w_.x0; x < w_.x1; ++x) {
        RenderedFrame::Pixel& px = out.pixels[index(x, y)];
        px.depth_m = std::numeric_limits<float>::infinity();
        if (!t_.settings.adaptive || !uniform(x, y)) {
          rays += sample_pixel(x, y, scratch, px);
        } else if (probe(x, y).segment >= 0) {
          shade_from_centre(probe(x, y), x, y, px);
        }
      }
    }
    return rays;
  }

 private:
  struct ToCamera {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
    Eigen::Vector3d operator()(const Eigen::Vector3d& x) const {
      return rotation * x + translation;
    }
  };
  std::vector<ToCamera> to_camera(std::span<const RigidMotion> motions) const {
    std::vector<ToCamera> out;
    for (const RigidMotion& m : motions)
      out.push_back({R_ * m.rotation.toRotationMatrix(),
                     R_ * m.translation_mm + c_.world_to_camera.translation_mm});
    return out;
  }

  struct Scratch {  // a worker's own
    std::vector<Eigen::Vector2d> offsets;
    std::vector<SegmentSamples> samples;
  };

  std::size_t index(int x, int y) const {
    return std::size_t(y - w_.y0) * std::size_t(w_.x1 - w_.x0) + std::size_t(x - w_.x0);
  }
  Surface& probe(int x, int y) { return probes_[index(x, y)]; }
  const Surface& probe(int x, int y) const { return probes_[index(x, y)]; }
  const Surface* probe_or_none(int x, int y) const {
    if (x < w_.x0 || y < w_.y0 || x >= w_.x1 || y >= w_.y1) return nullptr;
    return &probe(x, y);
  }

  // True when the pixel's centre ray stands for the whole pixel (see kDepthStep).
  bool uniform(int x, int y) const {
    const Surface& p = probe(x, y);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const Surface* q = probe_or_none(x + dx, y + dy);
        const int segment = q ? q->segment : -1;
        if (segment != p.segment) return false;
        if (segment < 0) continue;
        if (std::abs(q->depth_mm - p.depth_mm) > kDepthStep * p.depth_mm) return false;
        if (q->normal_cam.dot(p.normal_cam) < kCreaseCos) return false;
      }
    }
    return true;
  }

  // Traces up to kPacket rays through the camera-plane directions direction(lane) (nullopt: no
  // ray); fills each lane's surface. Returns the rays traced.
  template <typename Direction>
  std::size_t trace(int lanes, Surface* surfaces, Direction&& direction) const {
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[kPacket];
    Eigen::Vector3d dirs_cam[kPacket];
    std::size_t rays = 0;
    for (int lane = 0; lane < int(kPacket); ++lane) {
      valid[lane] = 0;
      if (lane >= lanes) continue;
      const std::optional<Eigen::Vector2d> xy = direction(lane);
      if (!xy) continue;
      valid[lane] = -1;
      dirs_cam[lane] = Eigen::Vector3d(xy->x(), xy->y(), 1.0);
      const Eigen::Vector3d dir = R_.transpose() * dirs_cam[lane];
      packet.ray.org_x[lane] = float(origin_.x());
      packet.ray.org_y[lane] = float(origin_.y());
      packet.ray.org_z[lane] = float(origin_.z());
      packet.ray.dir_x[lane] = float(dir.x());
      packet.ray.dir_y[lane] = float(dir.y());
      packet.ray.dir_z[lane] = float(dir.z());
      packet.ray.tnear[lane] = 0.0f;
      packet.ray.tfar[lane] = std::numeric_limits<float>::infinity();
      packet.ray.time[lane] = 0.0f;
      packet.ray.mask[lane] = ~0u;
      packet.ray.id[lane] = unsigned(lane);
      packet.ray.flags[lane] = 0;
      packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
      ++rays;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // neighbouring rays
    rtcIntersect16(valid, t_.top, &context, &packet);
    for (int lane = 0; lane < lanes; ++lane) {
      surfaces[lane] = Surface{};
      if (!valid[lane] || packet.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
      const int s = int(packet.hit.instID[0][lane]);
      const SegmentGeometry& g = t_.segments[std::size_t(s)];
      const auto& tri = g.triangles[packet.hit.primID[lane]];
      const double b1 = packet.hit.u[lane], b2 = packet.hit.v[lane], b0 = 1.0 - b1 - b2;
      const Eigen::Vector3d& dir_cam = dirs_cam[lane];
      Surface& out = surfaces[lane];
      out.segment = s;
      out.depth_mm = packet.ray.tfar[lane];  // the direction's z is 1: t is the camera depth
      out.rest_mm =
          b0 * g.positions_mm[tri[0]] + b1 * g.positions_mm[tri[1]] + b2 * g.positions_mm[tri[2]];
      const Eigen::Vector3d n_rest =
          g.normals.empty()
              ? Eigen::Vector3d((g.positions_mm[tri[1]] - g.positions_mm[tri[0]])
                                    .cross(g.positions_mm[tri[2]] - g.positions_mm[tri[0]]))
              : Eigen::Vector3d(b0 * g.normals[tri[0]] + b1 * g.normals[tri[1]] +
                                b2 * g.normals[tri[2]]);
      Eigen::Vector3d n = current_[std::size_t(s)].rotation * n_rest;
      if (n.squaredNorm() > 0) n.normalize();
      if (n.dot(dir_cam) > 0) n = -n;  // the side the camera sees
      const Eigen::Vector3d view = -dir_cam.normalized();
      out.normal_cam = n.cast<float>();
      out.shade =
          float(0.12 + 0.58 * std::max(0.0, n.dot(view)) + 0.30 * std::max(0.0, n.dot(key_light_)));
    }
    return rays;
  }

  // Pixels of the surface's segment where its rest point is at the neighbouring frames, minus
  // the sample position uv (v up); nullopt when the point is behind the camera there.
  std::optional<Eigen::Vector2d> motion(const std::vector<ToCamera>& to, int segment,
                                        const Eigen::Vector3d& rest,
                                        const Eigen::Vector2d& uv) const {
    const auto p = lens::project_camera(c_, to[std::size_t(segment)](rest));
    if (!p) return std::nullopt;
    return Eigen::Vector2d(p->x() - uv.x(), uv.y() - p->y());
  }

  void shade_from_centre(const Surface& s, int x, int y, RenderedFrame::Pixel& px) const {
    for (int i = 0; i < 3; ++i) px.rgba[i] = albedo_[i] * s.shade;
    px.rgba[3] = 1.0f;
    px.depth_m = float(s.depth_mm / 1000.0);
    for (int i = 0; i < 3; ++i) px.normal[i] = s.normal_cam[i];
    const Eigen::Vector2d uv(x, y);
    if (!poses_.next.empty())
      if (const auto m = motion(next_, s.segment, s.rest_mm, uv))
        px.forward[0] = float(m->x()), px.forward[1] = float(m->y());
    if (!poses_.previous.empty())
      if (const auto m = motion(previous_, s.segment, s.rest_mm, uv))
        px.backward[0] = float(m->x()), px.backward[1] = float(m->y());
    px.crypto[0] = t_.crypto_ids[std::size_t(s.segment)];
    px.crypto[1] = 1.0f;
  }

  // Every sample of the pixel (settings' count); returns the rays traced.
  std::size_t sample_pixel(int x, int y, Scratch& scratch, RenderedFrame::Pixel& px) const {
    const int spp = t_.settings.samples_per_pixel;
    std::vector<Eigen::Vector2d>& offsets = scratch.offsets;
    std::vector<SegmentSamples>& samples = scratch.samples;
    sample_positions(spp, std::uint64_t(y) * std::uint64_t(c_.width) + std::uint64_t(x), offsets);
    samples.clear();
    // Exact per sample where the corner table cannot help (no distortion: cheap anyway; a
    // corner beyond the lens's field): the pixel centre's ray first, its lens inversion
    // moved by the inverse of the lens's derivative there starts each sample's (one Newton
    // step ahead), which then converges in a step or two.
    std::optional<Eigen::Vector2d> centre;
    Eigen::Matrix2d step = Eigen::Matrix2d::Identity();
    bool centre_known = false;
    const auto exact_direction = [&](const Eigen::Vector2d& o) {
      if (!centre_known) {
        centre = lens::pixel_direction(c_, x, y);
        if (centre && c_.has_distortion()) step = lens::distortion_jacobian(c_, *centre).inverse();
        centre_known = true;
      }
      const Eigen::Vector2d start =
          centre ? Eigen::Vector2d(*centre + step * Eigen::Vector2d((o.x() - 0.5) / c_.fx,
                                                                    (o.y() - 0.5) / c_.fy))
                 : Eigen::Vector2d::Zero();
      return lens::pixel_direction(c_, x - 0.5 + o.x(), y - 0.5 + o.y(), centre ? &start : nullptr);
    };
    std::size_t rays = 0;
    int hits = 0;
    Eigen::Vector3d color = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    double nearest = std::numeric_limits<double>::infinity();
    for (int base = 0; base < spp; base += int(kPacket)) {
      const int lanes = std::min(int(kPacket), spp - base);
      Surface surfaces[kPacket];
      rays += trace(lanes, surfaces, [&](int lane) {
        const Eigen::Vector2d& o = offsets[std::size_t(base + lane)];
        std::optional<Eigen::Vector2d> xy;
        if (!t_.corners.empty()) xy = t_.corners.direction(x, y, o.x(), o.y());
        if (!xy) xy = exact_direction(o);
        return xy;
      });
      for (int lane = 0; lane < lanes; ++lane) {
        const Surface& h = surfaces[lane];
        if (h.segment < 0) continue;
        const Eigen::Vector2d& o = offsets[std::size_t(base + lane)];
        ++hits;
        color += (albedo_ * h.shade).cast<double>();
        normal += h.normal_cam.cast<double>();
        nearest = std::min(nearest, h.depth_mm);
        auto it = std::find_if(samples.begin(), samples.end(),
                               [&](const SegmentSamples& e) { return e.segment == h.segment; });
        if (it == samples.end()) {
          samples.push_back({h.segment, 0, Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero()});
          it = samples.end() - 1;
        }
        ++it->count;
        it->rest_sum += h.rest_mm;
        it->uv_sum += Eigen::Vector2d(x - 0.5 + o.x(), y - 0.5 + o.y());
      }
    }
    if (hits == 0) return rays;
    Eigen::Vector2d forward = Eigen::Vector2d::Zero(), backward = Eigen::Vector2d::Zero();
    int n_forward = 0, n_backward = 0;
    for (const SegmentSamples& e : samples) {
      const Eigen::Vector3d rest = e.rest_sum / e.count;
      const Eigen::Vector2d uv = e.uv_sum / e.count;
      if (!poses_.next.empty())
        if (const auto m = motion(next_, e.segment, rest, uv)) {
          forward += e.count * *m;
          n_forward += e.count;
        }
      if (!poses_.previous.empty())
        if (const auto m = motion(previous_, e.segment, rest, uv)) {
          backward += e.count * *m;
          n_backward += e.count;
        }
    }
    for (int i = 0; i < 3; ++i) px.rgba[i] = float(color[i] / spp);
    px.rgba[3] = float(double(hits) / spp);
    px.depth_m = float(nearest / 1000.0);
    if (normal.squaredNorm() > 0) normal.normalize();
    for (int i = 0; i < 3; ++i) px.normal[i] = float(normal[i]);
    if (n_forward) forward /= n_forward;
    if (n_backward) backward /= n_backward;
    for (int i = 0; i < 2; ++i)
      px.forward[i] = float(forward[i]), px.backward[i] = float(backward[i]);
    std::sort(samples.begin(), samples.end(), [](const auto& a, const auto& b) {
      return a.count != b.count ? a.count > b.count : a.segment < b.segment;
    });
    for (std::size_t r = 0; r < samples.size() && r < RenderedFrame::kCryptoRanks; ++r) {
      px.crypto[2 * r] = t_.crypto_ids[std::size_t(samples[r].segment)];
      px.crypto[2 * r + 1] = float(double(samples[r].count) / spp);
    }
    return rays;
  }

  const Tracer& t_;
  const StudioCamera& c_;
  const FramePoses& poses_;
  const Window w_;
  Eigen::Matrix3d R_;
  Eigen::Vector3d origin_;
  std::vector<ToCamera> current_, next_, previous_;
  const Eigen::Vector3d key_light_ = Eigen::Vector3d(0.4, -0.6, -0.7).normalized();
  const Eigen::Vector3f albedo_{0.61f, 0.35f, 0.26f};  // a neutral skin tone, linear
  std::vector<Surface> probes_;  // the window's centre rays, shared by every worker
};

void set_transform(RTCGeometry instance, const RigidMotion& m) {
  const Eigen::Matrix3d r = m.rotation.toRotationMatrix();
  float xfm[12];  // column-major 3 × 4
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) xfm[3 * col + row] = float(r(row, col));
  for (int row = 0; row < 3; ++row) xfm[9 + row] = float(m.translation_mm[row]);
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(instance);
}

std::unique_ptr<Tracer> open_tracer(const RenderModuleScene& in) {
  const HandScene& scene = *in.scene;
  auto t = std::make_unique<Tracer>();
  t->camera = scene.camera;
  t->settings = scene.settings;
  if (t->camera.has_distortion()) {
    t->corners = lens::PixelCorners(t->camera);
    const unsigned workers = t->settings.threads
                                 ? t->settings.threads
                                 : std::max(1u, std::thread::hardware_concurrency());
    const int rows = t->corners.rows(), per = (rows + int(workers) - 1) / int(workers);
    std::vector<std::jthread> threads;
    for (unsigned k = 0; k < workers; ++k)
      threads.emplace_back(
          [&t, k, per] { t->corners.build_rows(t->camera, int(k) * per, int(k + 1) * per); });
  }
  t->crypto_ids = in.crypto_ids;
  t->device = rtcNewDevice(nullptr);
  if (!t->device) throw std::runtime_error("Embree: cannot create a device");
  t->top = rtcNewScene(t->device);
  t->segments.resize(scene.meshes.size());
  for (std::size_t s = 0; s < scene.meshes.size(); ++s) {
    const TriangleMesh& mesh = scene.meshes[s];
    SegmentGeometry& g = t->segments[s];
    if (mesh.triangles.empty()) continue;
    for (const auto& p : mesh.positions_mm) g.positions_mm.push_back(p.cast<double>());
    for (const auto& n : mesh.normals) g.normals.push_back(n.cast<double>());
    g.triangles = mesh.triangles;
    g.scene = rtcNewScene(t->device);
    RTCGeometry geometry = rtcNewGeometry(t->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.positions_mm.size()));
    auto* indices = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(std::uint32_t), mesh.triangles.size()));
    if (!vertices || !indices) throw std::runtime_error(device_problem(t->device, "buffers"));
    for (std::size_t i = 0; i < mesh.positions_mm.size(); ++i)
      for (int k = 0; k < 3; ++k) vertices[3 * i + std::size_t(k)] = mesh.positions_mm[i][k];
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k)
        indices[3 * i + std::size_t(k)] = mesh.triangles[i][std::size_t(k)];
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(g.scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(g.scene);
    g.instance = rtcNewGeometry(t->device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g.instance, g.scene);
    set_transform(g.instance, RigidMotion{});
    rtcAttachGeometryByID(t->top, g.instance, unsigned(s));
  }
  rtcCommitScene(t->top);
  if (rtcGetDeviceError(t->device) != RTC_ERROR_NONE)
    throw std::runtime_error(device_problem(t->device, "building the scene"));
  return t;
}

RenderedFrame trace_frame(Tracer& t, const FramePoses& poses) {
  if (poses.current.size() != t.segments.size() ||
      (!poses.next.empty() && poses.next.size() != t.segments.size()) ||
      (!poses.previous.empty() && poses.previous.size() != t.segments.size()))
    throw std::runtime_error("render: one motion per segment expected");
  for (std::size_t s = 0; s < t.segments.size(); ++s)
    if (t.segments[s].instance) set_transform(t.segments[s].instance, poses.current[s]);
  rtcCommitScene(t.top);
  RenderedFrame out;
  out.width = t.camera.width;
  out.height = t.camera.height;
  const Window w = hand_window(t, poses.current);
  out.x0 = w.x0, out.y0 = w.y0, out.window_width = w.x1 - w.x0, out.window_height = w.y1 - w.y0;
  out.pixels.resize(std::size_t(out.window_width) * std::size_t(out.window_height));
  const unsigned workers =
      t.settings.threads ? t.settings.threads : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::size_t> rays(workers, 0);
  FrameTracer tracer(t, poses, w);
  // Every row's centre ray before any pixel compares its neighbours': two passes, each joined.
  const auto on_every_worker = [&](const auto& pass) {
    std::vector<std::jthread> threads;
    for (unsigned k = 0; k < workers; ++k) threads.emplace_back([&, k] { rays[k] += pass(k); });
  };
  on_every_worker([&](unsigned k) { return tracer.probe_rows(k, workers); });
  on_every_worker([&](unsigned k) { return tracer.shade_rows(k, workers, out); });
  for (std::size_t r : rays) out.rays += r;
  if (rtcGetDeviceError(t.device) != RTC_ERROR_NONE)
    throw std::runtime_error(device_problem(t.device, "tracing"));
  return out;
}

}  // namespace
}  // namespace glovebake

extern "C" {

__attribute__((visibility("default"))) int glovebake_render_open(
    const glovebake::RenderModuleScene* scene, void** state, std::string* error) {
  try {
    *state = glovebake::open_tracer(*scene).release();
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
    return 1;
  }
}

__attribute__((visibility("default"))) int glovebake_render_trace(
    void* state, const glovebake::FramePoses* poses, glovebake::RenderedFrame* out,
    std::string* error) {
  try {
    *out = glovebake::trace_frame(*static_cast<glovebake::Tracer*>(state), *poses);
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
    return 1;
  }
}

__attribute__((visibility("default"))) void glovebake_render_close(void* state) {
  delete static_cast<glovebake::Tracer*>(state);
}

}  // extern "C"
