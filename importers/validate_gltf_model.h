#pragma once
// Internal to importers/ and exporter/: validate_gltf's checks on a tinygltf model in memory,
// whose buffers may live elsewhere (the writer keeps its views outside the model until it
// writes them).

#include <functional>
#include <span>
#include <vector>

#include "importers/validate_gltf.h"

namespace tinygltf {
class Model;
}

namespace glovebake::detail {

/// The bytes of buffer view `view` (a valid index): its byteLength of them, or fewer when its
/// buffer ends sooner (a problem the validation reports).
using BufferViewBytes = std::function<std::span<const unsigned char>(int view)>;

/// validate_gltf (importers/validate_gltf.h) on `model`, its views' bytes from `view_bytes`.
std::vector<GltfProblem> validate_gltf_model(const tinygltf::Model& model,
                                             const BufferViewBytes& view_bytes);

}  // namespace glovebake::detail
