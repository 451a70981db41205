// libFuzzer target for the world-placement and camera readers: the first input byte picks the
// reader (rigid-body CSV, frame transform JSON, camera JSON); any input must give what the
// header promises (increasing times, unit rotations, finite values, a proper camera) or throw
// InputError.
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/errors.h"
#include "importers/read_camera.h"
#include "importers/read_root.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

void check_motion(const glovebake::RigidMotion& m) {
  GLOVEBAKE_FUZZ_CHECK(m.translation_mm.allFinite());
  GLOVEBAKE_FUZZ_CHECK(std::abs(m.rotation.norm() - 1.0) < 1e-9);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_root");
  if (size == 0) return 0;
  const int reader = data[0] % 3;
  const auto path = scratch.write(reader == 0 ? "body.csv" : "file.json", data + 1, size - 1);
  try {
    if (reader == 0) {
      const glovebake::RootTrack body = glovebake::read_rigid_body_csv(path, "");
      GLOVEBAKE_FUZZ_CHECK(body.motions.size() == body.size() &&
                           body.tracked.size() == body.size());
      for (std::size_t i = 0; i < body.size(); ++i) {
        GLOVEBAKE_FUZZ_CHECK(std::isfinite(body.times_s[i]));
        if (i) GLOVEBAKE_FUZZ_CHECK(body.times_s[i] > body.times_s[i - 1]);
        if (body.tracked[i]) check_motion(body.motions[i]);
      }
    } else if (reader == 1) {
      check_motion(glovebake::read_transform(path));
    } else {
      const glovebake::StudioCamera c = glovebake::read_camera(path);
      GLOVEBAKE_FUZZ_CHECK(c.width >= 1 && c.height >= 1 && c.fx > 0 && c.fy > 0);
      GLOVEBAKE_FUZZ_CHECK(c.cx >= 0 && c.cx <= c.width && c.cy >= 0 && c.cy <= c.height);
      check_motion(c.world_to_camera);
      if (c.track) {
        for (const glovebake::RigidMotion& m : c.track->world_to_camera) check_motion(m);
      }
    }
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
