// libFuzzer target for read_gltf_motion: any glTF must give a node tree with world matrices
// for every node at every sampled time and channels that name existing nodes, or throw
// InputError. Inputs starting with the GLB magic ("glTF") are read as motion.glb, others as
// motion.gltf (JSON). A file that reads is also sampled at 30 Hz (as the round-trip checks do),
// when its animations are at most a minute long: the number of samples follows the last key
// time, which a file may make as large as it likes.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/errors.h"
#include "importers/read_gltf_motion.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

constexpr double kLongestSampledS = 60.0;

void check_motion(const glovebake::GltfMotion& motion) {
  const int count = static_cast<int>(motion.nodes.size());
  for (int i = 0; i < count; ++i) {
    const int parent = motion.nodes[static_cast<std::size_t>(i)].parent;
    GLOVEBAKE_FUZZ_CHECK(parent >= -1 && parent < count && parent != i);
  }
  for (const auto& skin : motion.skins) {
    GLOVEBAKE_FUZZ_CHECK(skin.inverse_bind.size() == skin.joints.size());
    for (int joint : skin.joints) GLOVEBAKE_FUZZ_CHECK(joint >= 0 && joint < count);
  }
  for (const auto& animation : motion.animations) {
    GLOVEBAKE_FUZZ_CHECK(animation.world.size() == animation.times_s.size() * motion.nodes.size());
    GLOVEBAKE_FUZZ_CHECK(std::is_sorted(animation.times_s.begin(), animation.times_s.end()));
    for (double t : animation.times_s) GLOVEBAKE_FUZZ_CHECK(std::isfinite(t));
    for (const auto& channel : animation.channels) {
      GLOVEBAKE_FUZZ_CHECK(channel.node >= 0 && channel.node < count);
      GLOVEBAKE_FUZZ_CHECK(channel.width > 0 &&
                           channel.values.size() % static_cast<std::size_t>(channel.width) == 0);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_gltf_motion");
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto path = scratch.write(glb ? "motion.glb" : "motion.gltf", data, size);
  try {
    const glovebake::GltfMotion motion = glovebake::read_gltf_motion(path);
    check_motion(motion);
    const bool short_enough =
        std::all_of(motion.animations.begin(), motion.animations.end(), [](const auto& animation) {
          return animation.times_s.empty() || animation.times_s.back() <= kLongestSampledS;
        });
    if (short_enough) check_motion(glovebake::read_gltf_motion(path, 30.0));
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
