#pragma once
// Internal to the exporter: the glTF file's one binary buffer, its views and their accessors.

#include <cassert>
#include <cstddef>
#include <limits>
#include <memory>
#include <ostream>
#include <span>
#include <vector>

#include "exporter/gltf_model.h"

namespace glovebake::detail {

/// The one binary buffer, as a list of views laid out 4-byte aligned: small arrays (meshes,
/// key times) copied in, and key arrays referenced where node_keys computed them (hundreds of
/// MiB for a long take: copying them once more would cost as much as computing them). Written
/// out view by view. Adds buffer 0 to `model`, and the views and accessors it is asked for.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model);

  /// Copies `size` bytes; returns the bufferView index.
  int add_view(const void* data, std::size_t size, int target);

  /// References `size` bytes at `data`, which must stay unchanged until the buffer is written.
  int add_external_view(const void* data, std::size_t size, int target);

  /// The bytes of view `view` (its byteLength of them).
  std::span<const unsigned char> view_bytes(int view) const;

  std::size_t size() const { return size_; }

  /// Writes the buffer's bytes (views and the zeros between them) to `out`.
  void write(std::ostream& out) const;

  /// The buffer as one array (for a .gltf, whose buffer is a data URI).
  std::vector<unsigned char> bytes() const;

  /// Appends an accessor (view -1: none, as Draco's); returns its index.
  int add_accessor(int view, int component_type, int type, std::size_t count,
                   std::vector<double> min = {}, std::vector<double> max = {});

  /// Float vectors (Eigen fixed-size, float) as VEC2/3/4 in a view of their own; min/max when
  /// `bounds`. Returns the accessor index.
  template <typename Vec>
  int add_floats(const std::vector<Vec>& values, int type, int target, bool bounds) {
    constexpr int n = Vec::RowsAtCompileTime;
    std::vector<float> flat;
    flat.reserve(values.size() * n);
    Vec lo = Vec::Constant(std::numeric_limits<float>::infinity());
    Vec hi = Vec::Constant(-std::numeric_limits<float>::infinity());
    for (const Vec& v : values) {
      for (int c = 0; c < n; ++c) flat.push_back(v[c]);
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const int view = add_view(flat.data(), flat.size() * sizeof(float), target);
    std::vector<double> min, max;
    if (bounds) {
      for (int c = 0; c < n; ++c) {
        min.push_back(lo[c]);
        max.push_back(hi[c]);
      }
    }
    return add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, type, values.size(), min, max);
  }

 private:
  struct Slice {
    const unsigned char* data;  // the caller's (external) or one of owned_
    std::size_t size;
  };

  int add(const Slice& slice, int target);
  const unsigned char* view_data(std::size_t view) const;

  tinygltf::Model& model_;
  std::vector<std::unique_ptr<unsigned char[]>> owned_;  // the copied views
  std::vector<Slice> slices_;
  std::size_t size_ = 0;
};

}  // namespace glovebake::detail
