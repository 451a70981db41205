#include "exporter/gltf_animation.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <vector>

#include "exporter/gltf_nodes.h"

namespace glovebake::detail {
namespace {

// A key selection must fit its take: one entry per segment, each channel ascending frames,
// one key {0} or the first and the last frame. A violation is the caller's bug.
void check_selection(const std::vector<KeySelection>& selection, std::size_t segments,
                     std::size_t frames) {
  if (selection.size() != segments)
    throw std::invalid_argument("key selection: one entry per segment expected");
  for (const KeySelection& s : selection) {
    for (const std::vector<std::uint32_t>* list : {&s.rotation_frames, &s.translation_frames}) {
      const bool ok = list->size() == 1
                          ? list->front() == 0
                          : list->size() > 1 && list->front() == 0 && list->back() == frames - 1 &&
                                std::is_sorted(list->begin(), list->end()) &&
                                std::adjacent_find(list->begin(), list->end()) == list->end();
      if (!ok)
        throw std::invalid_argument(
            "key selection: a channel's frames are not {0} or 0 .. last ascending");
    }
    if ((!s.rotations.empty() && s.rotations.size() != s.rotation_frames.size()) ||
        (!s.translations_mm.empty() && s.translations_mm.size() != s.translation_frames.size())) {
      throw std::invalid_argument("key selection: values are not one per frame");
    }
  }
}

// One take's animation as it is laid out: its samplers and channels in segment order, the time
// accessors made as the channels first need them.
class AnimationWriter {
 public:
  AnimationWriter(tinygltf::Model& model, BufferWriter& writer, const RigPlacement& placement,
                  const TakeStream& take, GltfSummary& summary)
      : model_(model),
        writer_(writer),
        axes_(placement.axes),
        take_(take),
        summary_(summary),
        times_(take.frames),
        every_frame_(take.frames),
        first_frame_{0} {
    animation_.name = take.name;
    // The key rate and frame count, which glTF's seconds do not say: an importer needs them to
    // put keys on whole frames (exporter/blender_import.py sets Blender's scene from them).
    tinygltf::Value::Object extras;
    extras["fps"] = tinygltf::Value(take.fps);
    extras["frames"] = tinygltf::Value(static_cast<int>(take.frames));
    // Per-frame tables: one float accessor each, named from here (no glTF object uses them).
    // Referenced where they are, as the keys (two floats per sensor and segment per frame: a
    // copy would cost a long take 60 MiB and the buffer's growth twice that).
    for (const FrameTable& table : take.tables) {
      if (table.columns.empty() || table.values.size() != take.frames * table.columns.size())
        throw std::invalid_argument("frame table " + table.key + ": not frames x columns values");
      tinygltf::Value::Array columns;
      for (const std::string& c : table.columns) columns.emplace_back(c);
      tinygltf::Value::Object entry;
      entry["accessor"] = tinygltf::Value(writer_.add_accessor(
          writer_.add_external_view(table.values.data(), table.values.size() * sizeof(float), 0),
          TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, table.values.size()));
      entry["columns"] = tinygltf::Value(columns);
      entry["unit"] = tinygltf::Value(table.unit);
      extras[table.key] = tinygltf::Value(entry);
    }
    animation_.extras = tinygltf::Value(extras);
    for (std::size_t f = 0; f < take.frames; ++f) {
      times_[f] = static_cast<float>(static_cast<double>(f) / take.fps);
      every_frame_[f] = static_cast<std::uint32_t>(f);
    }
  }

  /// Node `node`'s translation channel: the selection's values when it has them, else the
  /// computed keys at the selection's frames (every frame, or one when constant, without one).
  void translation(int node, const KeySelection* selected, const NodeKeys* k) {
    const std::vector<double>& rest = model_.nodes[static_cast<std::size_t>(node)].translation;
    const Eigen::Vector3d rest_t(rest[0], rest[1], rest[2]);
    if (selected != nullptr && !selected->translations_mm.empty()) {
      const std::vector<std::uint32_t>& t_frames = selected->translation_frames;
      std::vector<float> values;
      values.reserve(3 * t_frames.size());
      for (const Eigen::Vector3d& t_mm : selected->translations_mm) {
        const Eigen::Vector3d t = kMmToM * (axes_ * t_mm);  // exact: the keys are float metres
        for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(t[c]));
      }
      if (t_frames.size() == 1 &&
          (kMmToM * (axes_ * selected->translations_mm[0]) - rest_t).lpNorm<Eigen::Infinity>() <=
              kConstantTolerance) {
        ++summary_.channels_omitted;
      } else {
        add_channel(node, "translation",
                    writer_.add_view(values.data(), values.size() * sizeof(float), 0), false,
                    TINYGLTF_TYPE_VEC3, t_frames);
      }
      return;
    }
    const std::vector<std::uint32_t>& t_frames =
        chosen(selected ? &selected->translation_frames : nullptr, k->translation_constant);
    if (t_frames.size() == 1 &&
        (k->first_translation - rest_t).lpNorm<Eigen::Infinity>() <= kConstantTolerance) {
      ++summary_.channels_omitted;
    } else {
      add_computed(node, "translation", k->translation, 3, TINYGLTF_TYPE_VEC3, t_frames);
    }
  }

  /// Node `node`'s rotation channel, chosen as its translation's; a selection's values as
  /// normalised shorts when it says so.
  void rotation(int node, const KeySelection* selected, const NodeKeys* k) {
    if (selected != nullptr && !selected->rotations.empty()) {
      const std::vector<std::uint32_t>& r_frames = selected->rotation_frames;
      // The rig→glTF axes are a signed permutation: x y z move exactly, w stays.
      auto gltf_rotation = [&](const Eigen::Quaterniond& q) {
        const Eigen::Vector3d v = axes_ * q.vec();
        return Eigen::Vector4d(v[0], v[1], v[2], q.w());
      };
      if (r_frames.size() == 1 && is_identity(selected->rotations[0])) {
        ++summary_.channels_omitted;
      } else if (selected->rotation_shorts) {
        std::vector<std::int16_t> values;
        values.reserve(4 * r_frames.size());
        for (const Eigen::Quaterniond& q : selected->rotations) {
          const Eigen::Vector4d g = gltf_rotation(q);
          for (int c = 0; c < 4; ++c)
            values.push_back(static_cast<std::int16_t>(std::lround(g[c] * 32767.0)));
        }
        add_channel(node, "rotation",
                    writer_.add_view(values.data(), values.size() * sizeof(std::int16_t), 0), true,
                    TINYGLTF_TYPE_VEC4, r_frames);
      } else {
        std::vector<float> values;
        values.reserve(4 * r_frames.size());
        for (const Eigen::Quaterniond& q : selected->rotations) {
          const Eigen::Vector4d g = gltf_rotation(q);
          for (int c = 0; c < 4; ++c) values.push_back(static_cast<float>(g[c]));
        }
        add_channel(node, "rotation",
                    writer_.add_view(values.data(), values.size() * sizeof(float), 0), false,
                    TINYGLTF_TYPE_VEC4, r_frames);
      }
      return;
    }
    const std::vector<std::uint32_t>& r_frames =
        chosen(selected ? &selected->rotation_frames : nullptr, k->rotation_constant);
    if (r_frames.size() == 1 && is_identity(k->first_rotation)) {
      ++summary_.channels_omitted;
    } else {
      add_computed(node, "rotation", k->rotation, 4, TINYGLTF_TYPE_VEC4, r_frames);
    }
  }

  /// The camera node's translation and rotation at every frame: a moving camera's poses.
  void camera(const RigPlacement& placement, const std::vector<RigidMotion>& poses) {
    if (poses.size() != take_.frames)
      throw std::invalid_argument("camera poses: not one per frame of " + take_.name);
    int node = -1;
    for (std::size_t n = 0; n < model_.nodes.size(); ++n)
      if (model_.nodes[n].camera >= 0) node = static_cast<int>(n);
    if (node < 0) throw std::invalid_argument("camera poses without a camera node");
    std::vector<float> translations, rotations;
    translations.reserve(3 * poses.size());
    rotations.reserve(4 * poses.size());
    Eigen::Vector4d previous = Eigen::Vector4d::Zero();
    for (const RigidMotion& pose : poses) {
      const CameraNodeTrs trs = camera_node_trs(placement, pose);
      Eigen::Vector4d q = trs.rotation_xyzw;
      if (q.dot(previous) < 0) q = -q;  // one hemisphere: LINEAR keys take the short way
      previous = q;
      for (int c = 0; c < 3; ++c) translations.push_back(static_cast<float>(trs.translation_m[c]));
      for (int c = 0; c < 4; ++c) rotations.push_back(static_cast<float>(q[c]));
    }
    add_channel(node, "translation",
                writer_.add_view(translations.data(), translations.size() * sizeof(float), 0),
                false, TINYGLTF_TYPE_VEC3, every_frame_);
    add_channel(node, "rotation",
                writer_.add_view(rotations.data(), rotations.size() * sizeof(float), 0), false,
                TINYGLTF_TYPE_VEC4, every_frame_);
  }

  /// Adds the animation to the model; glTF needs at least one channel: a take in which no
  /// segment moves keeps the root at rest.
  void finish() {
    if (animation_.channels.empty()) {
      summary_.warnings.push_back(take_source(take_) +
                                  ": no segment moves; written as one rest key of the root");
      const std::vector<double>& rest = model_.nodes[0].translation;
      const std::vector<float> value{static_cast<float>(rest[0]), static_cast<float>(rest[1]),
                                     static_cast<float>(rest[2])};
      add_channel(0, "translation", writer_.add_view(value.data(), value.size() * sizeof(float), 0),
                  false, TINYGLTF_TYPE_VEC3, first_frame_);
      --summary_.channels_omitted;
    }
    model_.animations.push_back(std::move(animation_));
  }

 private:
  // One time accessor per distinct frame list (every frame, frame 0, or a selection's).
  int input(const std::vector<std::uint32_t>& list) {
    auto [it, inserted] = time_accessors_.try_emplace(list, -1);
    if (inserted) {
      std::vector<float> kept(list.size());
      for (std::size_t i = 0; i < list.size(); ++i) kept[i] = times_[list[i]];
      it->second =
          writer_.add_accessor(writer_.add_view(kept.data(), kept.size() * sizeof(float), 0),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, kept.size(),
                               {kept.front()}, {kept.back()});
    }
    return it->second;
  }

  // `view` holds the keys of `key_frames`: floats, or (rotations) normalised shorts.
  void add_channel(int node, const char* path, int view, bool shorts, int type,
                   const std::vector<std::uint32_t>& key_frames) {
    const std::size_t keys = key_frames.size();
    tinygltf::AnimationSampler sampler;
    sampler.input = input(key_frames);
    sampler.output = writer_.add_accessor(
        view, shorts ? TINYGLTF_COMPONENT_TYPE_SHORT : TINYGLTF_COMPONENT_TYPE_FLOAT, type, keys);
    model_.accessors.back().normalized = shorts;
    summary_.quantised_rotation_channels += shorts ? 1 : 0;
    sampler.interpolation = "LINEAR";
    animation_.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation_.samplers.size() - 1);
    channel.target_node = node;
    channel.target_path = path;
    animation_.channels.push_back(channel);
    ++summary_.channels_written;
    summary_.keys_written += keys;
  }

  // Keys of a node's channel from node_keys: `width` floats per frame at `values`. Every frame
  // (or the first, constant) are referenced in place; a selection's frames are copied out.
  void add_computed(int node, const char* path, const float* values, std::size_t width, int type,
                    const std::vector<std::uint32_t>& key_frames) {
    int view = -1;
    if (&key_frames == &every_frame_ || &key_frames == &first_frame_) {
      view = writer_.add_external_view(values, key_frames.size() * width * sizeof(float), 0);
    } else {
      std::vector<float> kept(width * key_frames.size());
      for (std::size_t i = 0; i < key_frames.size(); ++i) {
        std::copy_n(values + width * key_frames[i], width,
                    kept.begin() + static_cast<std::ptrdiff_t>(width * i));
      }
      view = writer_.add_view(kept.data(), kept.size() * sizeof(float), 0);
    }
    add_channel(node, path, view, false, type, key_frames);
  }

  // The frames of one channel to write: the selection's, else all (one when constant).
  const std::vector<std::uint32_t>& chosen(const std::vector<std::uint32_t>* selected,
                                           bool constant) const {
    if (selected != nullptr) return *selected;
    return constant ? first_frame_ : every_frame_;
  }

  tinygltf::Model& model_;
  BufferWriter& writer_;
  const Eigen::Matrix3d& axes_;
  const TakeStream& take_;
  GltfSummary& summary_;
  tinygltf::Animation animation_;
  std::vector<float> times_;  // of every frame, float seconds
  std::map<std::vector<std::uint32_t>, int> time_accessors_;
  std::vector<std::uint32_t> every_frame_;
  const std::vector<std::uint32_t> first_frame_;
};

}  // namespace

TakeKeys write_animation(tinygltf::Model& model, BufferWriter& writer,
                         const RigPlacement& placement, const TakeStream& take, unsigned threads,
                         const std::function<void(std::size_t)>& progress, GltfSummary& summary) {
  const std::size_t segments = placement.rig.segments.size();
  assert(take.frames > 0);
  const std::vector<KeySelection>* selection = take.keys.empty() ? nullptr : &take.keys;
  if (selection != nullptr) check_selection(*selection, segments, take.frames);
  AnimationWriter animation(model, writer, placement, take, summary);

  // The selection's own key values where it has them (a reduction's fitted keys), else the
  // take's local keys (at the selected frames).
  const bool selection_has_values = keys_hold_values(take);
  TakeKeys keys = selection_has_values ? TakeKeys{}
                                       : node_keys(placement.rig, take, placement.axes,
                                                   placement.pivots_mm, threads, progress);
  for (std::size_t s = 0; s < segments; ++s) {
    const KeySelection* selected = selection ? &(*selection)[s] : nullptr;
    const NodeKeys* k = selection_has_values ? nullptr : &keys.nodes[s];
    animation.translation(static_cast<int>(s), selected, k);
    animation.rotation(static_cast<int>(s), selected, k);
  }
  if (!take.camera_poses.empty()) animation.camera(placement, take.camera_poses);
  animation.finish();
  return keys;
}

}  // namespace glovebake::detail
