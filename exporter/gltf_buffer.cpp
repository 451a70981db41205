#include "exporter/gltf_buffer.h"

#include <algorithm>
#include <memory>
#include <utility>

namespace glovebake::detail {

BufferWriter::BufferWriter(tinygltf::Model& model) : model_(model) {
  model_.buffers.emplace_back();
}

int BufferWriter::add_view(const void* data, std::size_t size, int target) {
  // A copy of its own: one growing array would reallocate, holding up to twice the copies.
  auto& copy = owned_.emplace_back(std::make_unique_for_overwrite<unsigned char[]>(size));
  std::copy_n(static_cast<const unsigned char*>(data), size, copy.get());
  return add(Slice{copy.get(), size}, target);
}

int BufferWriter::add_external_view(const void* data, std::size_t size, int target) {
  return add(Slice{static_cast<const unsigned char*>(data), size}, target);
}

const unsigned char* BufferWriter::view_data(std::size_t view) const {
  return slices_.at(view).data;
}

std::span<const unsigned char> BufferWriter::view_bytes(int view) const {
  const auto v = static_cast<std::size_t>(view);
  return {view_data(v), slices_.at(v).size};
}

void BufferWriter::write(std::ostream& out) const {
  static constexpr char kZeros[4] = {0, 0, 0, 0};
  std::size_t at = 0;
  for (std::size_t v = 0; v < slices_.size(); ++v) {
    const std::size_t offset = model_.bufferViews[v].byteOffset;
    out.write(kZeros, static_cast<std::streamsize>(offset - at));
    out.write(reinterpret_cast<const char*>(view_data(v)),
              static_cast<std::streamsize>(slices_[v].size));
    at = offset + slices_[v].size;
  }
}

std::vector<unsigned char> BufferWriter::bytes() const {
  std::vector<unsigned char> out(size_, 0);
  for (std::size_t v = 0; v < slices_.size(); ++v) {
    std::copy_n(view_data(v), slices_[v].size, out.begin() + model_.bufferViews[v].byteOffset);
  }
  return out;
}

int BufferWriter::add_accessor(int view, int component_type, int type, std::size_t count,
                               std::vector<double> min, std::vector<double> max) {
  tinygltf::Accessor accessor;
  accessor.bufferView = view;
  accessor.componentType = component_type;
  accessor.type = type;
  accessor.count = count;
  accessor.minValues = std::move(min);
  accessor.maxValues = std::move(max);
  model_.accessors.push_back(accessor);
  return static_cast<int>(model_.accessors.size() - 1);
}

int BufferWriter::add(const Slice& slice, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = (size_ + 3) / 4 * 4;
  view.byteLength = slice.size;
  view.target = target;
  size_ = view.byteOffset + slice.size;
  model_.bufferViews.push_back(view);
  slices_.push_back(slice);
  assert(slices_.size() == model_.bufferViews.size());
  return static_cast<int>(model_.bufferViews.size() - 1);
}

}  // namespace glovebake::detail
