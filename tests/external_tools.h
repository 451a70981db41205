#pragma once
// Shared by the tests that check outputs with other people's programs (Khronos glTF-Validator,
// assimp, headless Blender): running a command, skipping when a tool is missing (failing under
// CI=true), and the expectation file tests/external/blender_check.py reads.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/hand.h"
#include "core/motion.h"
#include "exporter/write_gltf.h"
#include "importers/read_gltf_motion.h"

namespace glovebake::testing {

/// tests/external: validate.mjs, blender_check.py and the validator's node_modules.
inline const std::filesystem::path kExternal =
    std::filesystem::path(GLOVEBAKE_SOURCE_DIR) / "tests/external";

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

/// Single-quoted for the shell, each ' written as '\''.
inline std::string shell_quoted(const std::filesystem::path& p) {
  std::string out = "'";
  for (char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Runs a shell command; returns its exit status (-1 when it did not exit normally) and puts
/// stdout and stderr together into `output`.
inline int run_command(const std::string& command, std::string& output) {
  output.clear();
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((command + " 2>&1").c_str(), "r"), pclose);
  if (!pipe) return -1;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe.get())) output.append(buffer, n);
  const int status = pclose(pipe.release());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline bool have_command(const std::string& name) {
  std::string ignored;
  return run_command("command -v " + name, ignored) == 0;
}

inline bool have_validator() {
  return have_command("node") &&
         std::filesystem::exists(kExternal / "node_modules/gltf-validator/package.json");
}

/// Skips the test when a tool is missing; fails it instead under CI=true.
#define REQUIRE_TOOL(available, what)                                                              \
  do {                                                                                             \
    if (!(available)) {                                                                            \
      if (::glovebake::testing::in_ci()) FAIL() << what << " is missing, and CI=true requires it"; \
      GTEST_SKIP() << what << " is missing (scripts/install-deps.sh --test)";                      \
    }                                                                                              \
  } while (false)

/// Blender's frame is Z-up: blender (x, y, z) = glTF (x, −z, y).
inline Eigen::Vector3d to_blender(const Eigen::Vector3d& gltf) {
  return {gltf.x(), -gltf.z(), gltf.y()};
}

inline nlohmann::json json_vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// What one exported take should look like: its key rate and count, and where a segment's
/// markers are at a key (rig frame, mm, in Segment::markers order).
struct ExpectedTake {
  std::string name;
  double fps = 0.0;
  std::size_t frame_count = 0;
  std::function<std::vector<Eigen::Vector3d>(std::size_t key, std::size_t segment)> markers_mm;
};

/// The markers a PoseTrack puts at each key: its motions applied to the reference markers.
/// Keeps references to `rig` and `take`.
inline ExpectedTake expected_take(const HandRig& rig, const PoseTrack& take) {
  ExpectedTake out{take.name, take.fps, take.frame_count(), {}};
  out.markers_mm = [&rig, &take](std::size_t key, std::size_t segment) {
    std::vector<Eigen::Vector3d> markers;
    for (int m : rig.segments[segment].markers)
      markers.push_back(take.at(key, segment).apply(rig.reference_mm[m]));
    return markers;
  };
  return out;
}

/// EXPECTED.json for tests/external/blender_check.py (its header describes the fields), for a
/// file written from `rig` (rig frame Z-up) with node origins `pivots_mm` and one animation per
/// entry of `takes`, in order. vertex_counts: per segment. `motion` is the file as read back;
/// it gives each segment's key count per take (Blender must show the same). Checked keys: the
/// first, the middle and the last of each take; tolerance 0.01 mm.
inline nlohmann::json blender_expectations(const HandRig& rig,
                                           std::span<const std::size_t> vertex_counts,
                                           std::span<const ExpectedTake> takes,
                                           const GltfMotion& motion,
                                           std::span<const Eigen::Vector3d> pivots_mm, bool skin) {
  const Eigen::Matrix4d c = rig_to_gltf(GltfOptions::UpAxis::z_up);
  auto blender = [&](const Eigen::Vector3d& p_mm) {
    return to_blender(c.topLeftCorner<3, 3>() * p_mm);
  };
  nlohmann::json out;
  out["mode"] = skin ? "skin" : "nodes";
  out["scene_fps"] = 30;
  out["tolerance_m"] = 1e-5;  // 0.01 mm
  for (std::size_t s = 0; s < rig.segments.size(); ++s) {
    const Segment& segment = rig.segments[s];
    nlohmann::json j;
    j["name"] = segment.name;
    j["parent"] = segment.parent < 0 ? nlohmann::json(nullptr)
                                     : nlohmann::json(rig.segments[segment.parent].name);
    const Eigen::Vector3d parent_pivot =
        segment.parent < 0 ? Eigen::Vector3d::Zero() : pivots_mm[segment.parent];
    j["rest_location"] = json_vector(blender(pivots_mm[s] - parent_pivot));
    for (int m : segment.markers) {
      const Eigen::Vector3d p = rig.reference_mm[m];
      j["markers_world_rest"].push_back(json_vector(blender(p)));
      j["markers_local"].push_back(json_vector(blender(p - pivots_mm[s])));
    }
    j["vertex_count"] = vertex_counts[s];
    out["segments"].push_back(j);
  }
  out["takes"] = nlohmann::json::array();
  for (std::size_t t = 0; t < takes.size(); ++t) {
    const ExpectedTake& take = takes[t];
    nlohmann::json j;
    j["name"] = take.name;
    j["fps"] = take.fps;
    j["frame_count"] = take.frame_count;
    for (const Segment& segment : rig.segments) j["max_keys"][segment.name] = 0;
    for (const GltfChannel& channel : motion.animations.at(t).channels) {
      auto& keys = j["max_keys"][motion.nodes[channel.node].name];
      keys = std::max(keys.get<std::size_t>(), channel.times_s.size());
    }
    const std::size_t last = take.frame_count - 1;
    for (std::size_t k : {std::size_t{0}, last / 2, last}) {
      nlohmann::json check;
      check["key"] = k;
      check["time_s"] = static_cast<double>(static_cast<float>(static_cast<double>(k) / take.fps));
      for (std::size_t s = 0; s < rig.segments.size(); ++s) {
        for (const Eigen::Vector3d& p : take.markers_mm(k, s)) {
          check["markers"][rig.segments[s].name].push_back(json_vector(blender(p)));
        }
      }
      j["checks"].push_back(check);
    }
    out["takes"].push_back(j);
  }
  return out;
}

/// The blender command line for one file and its expectations (Draco through `draco_library`).
inline std::string blender_check_command(const std::filesystem::path& file,
                                         const std::filesystem::path& expected,
                                         const std::filesystem::path& draco_library) {
  return "BLENDER_EXTERN_DRACO_LIBRARY_PATH=" + shell_quoted(draco_library) +
         " blender -b --factory-startup --python-exit-code 1 --python " +
         shell_quoted(kExternal / "blender_check.py") + " -- " + shell_quoted(file) + " " +
         shell_quoted(expected);
}

}  // namespace glovebake::testing
