#include "exporter/encode_draco_primitive.h"

#include <draco/attributes/geometry_attribute.h>
#include <draco/attributes/point_attribute.h>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace glovebake::detail {
namespace {

// Adds one attribute with identity point mapping; `data` holds count × components values of T.
template <typename T>
int add_attribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, int components,
                  draco::DataType data_type, bool normalized, const T* data, std::size_t count) {
  draco::GeometryAttribute attribute;
  attribute.Init(type, nullptr, static_cast<std::uint8_t>(components), data_type, normalized,
                 static_cast<std::int64_t>(sizeof(T) * components), 0);
  const int id = mesh.AddAttribute(attribute, true, static_cast<std::uint32_t>(count));
  draco::PointAttribute* added = mesh.attribute(id);
  for (std::size_t i = 0; i < count; ++i) {
    added->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)),
                             data + i * components);
  }
  return static_cast<int>(added->unique_id());
}

}  // namespace

DracoPrimitive encode_draco_primitive(const PrimitiveStreams& streams,
                                      const DracoSettings& settings) {
  const std::size_t n = streams.positions.size();
  draco::Mesh mesh;
  mesh.set_num_points(static_cast<std::uint32_t>(n));
  for (const auto& t : streams.triangles) {
    mesh.AddFace({draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])});
  }

  DracoPrimitive out;
  out.position_id = add_attribute(mesh, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32,
                                  false, streams.positions.data()->data(), n);
  if (!streams.normals.empty()) {
    out.normal_id = add_attribute(mesh, draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32,
                                  false, streams.normals.data()->data(), n);
  }
  if (!streams.uvs.empty()) {
    out.uv_id = add_attribute(mesh, draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32,
                              false, streams.uvs.data()->data(), n);
  }
  if (!streams.colors.empty()) {
    out.color_id = add_attribute(mesh, draco::GeometryAttribute::COLOR, 4, draco::DT_FLOAT32, false,
                                 streams.colors.data()->data(), n);
  }
  if (!streams.joints.empty()) {
    if (settings.joints_16bit) {
      out.joints_id = add_attribute(mesh, draco::GeometryAttribute::GENERIC, 4, draco::DT_UINT16,
                                    false, streams.joints.data()->data(), n);
    } else {
      std::vector<std::uint8_t> narrow(4 * n);
      for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 4; ++c)
          narrow[4 * i + c] = static_cast<std::uint8_t>(streams.joints[i][c]);
      }
      out.joints_id = add_attribute(mesh, draco::GeometryAttribute::GENERIC, 4, draco::DT_UINT8,
                                    false, narrow.data(), n);
    }
  }
  if (!streams.weights.empty()) {
    // GENERIC attributes are not quantised (no bits set for the type): weights stay exact.
    out.weights_id = add_attribute(mesh, draco::GeometryAttribute::GENERIC, 4, draco::DT_FLOAT32,
                                   false, streams.weights.data()->data(), n);
  }

  draco::Encoder encoder;
  const int speed = 10 - std::clamp(settings.compression_level, 0, 10);
  encoder.SetSpeedOptions(speed, speed);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, settings.position_bits);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, settings.normal_bits);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, settings.uv_bits);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::COLOR, settings.color_bits);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok()) {
    throw std::runtime_error("Draco encoding failed: " + std::string(status.error_msg()));
  }
  out.bytes.assign(buffer.data(), buffer.data() + buffer.size());

  // Decode again: edgebreaker may reorder, split or drop points and faces, and the accessors
  // must state what a decoder produces.
  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(out.bytes.data()), out.bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&in);
  if (!decoded.ok()) {
    throw std::runtime_error("Draco decoding of our own bitstream failed: " +
                             std::string(decoded.status().error_msg()));
  }
  const std::unique_ptr<draco::Mesh>& back = decoded.value();
  out.point_count = back->num_points();
  out.index_count = back->num_faces() * 3;
  const draco::PointAttribute* positions = back->GetAttributeByUniqueId(out.position_id);
  if (positions == nullptr) throw std::runtime_error("Draco lost the POSITION attribute");
  out.position_min.setConstant(std::numeric_limits<float>::infinity());
  out.position_max.setConstant(-std::numeric_limits<float>::infinity());
  for (draco::PointIndex p(0); p < back->num_points(); ++p) {
    Eigen::Vector3f v;
    positions->ConvertValue<float>(positions->mapped_index(p), 3, v.data());
    out.position_min = out.position_min.cwiseMin(v);
    out.position_max = out.position_max.cwiseMax(v);
  }
  return out;
}

}  // namespace glovebake::detail
