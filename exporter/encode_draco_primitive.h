#pragma once
// Internal to the exporter: one glTF primitive through Draco (encode, then decode to learn what
// a reader will get). Keeps Draco's types out of write_gltf.cpp.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace glovebake::detail {

/// One primitive's vertex streams in glTF units (empty stream = absent attribute).
struct PrimitiveStreams {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector2f> uvs;     // glTF convention (origin top-left)
  std::vector<Eigen::Vector4f> colors;  // linear RGBA
  std::vector<std::array<std::uint16_t, 4>> joints;
  std::vector<Eigen::Vector4f> weights;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

struct DracoSettings {
  int position_bits = 14;
  int normal_bits = 10;
  int uv_bits = 12;
  int color_bits = 10;
  int compression_level = 7;  // 0..10
  bool joints_16bit = false;  // JOINTS_0 as uint16 instead of uint8
};

/// A Draco bitstream and, from decoding it again, the counts and bounds its accessors need.
/// Attribute ids are Draco unique ids for the extension's "attributes" map; -1 = absent.
struct DracoPrimitive {
  std::vector<std::uint8_t> bytes;
  std::uint32_t point_count = 0;
  std::uint32_t index_count = 0;
  Eigen::Vector3f position_min = Eigen::Vector3f::Zero();
  Eigen::Vector3f position_max = Eigen::Vector3f::Zero();
  int position_id = -1, normal_id = -1, uv_id = -1, color_id = -1, joints_id = -1, weights_id = -1;
};

/// Throws std::runtime_error when Draco fails (a bug or an unsupported mesh, not bad input).
DracoPrimitive encode_draco_primitive(const PrimitiveStreams& streams,
                                      const DracoSettings& settings);

}  // namespace glovebake::detail
