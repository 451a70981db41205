#pragma once
// Base64 (RFC 4648, with padding) for binary arrays inside JSON files (the model file's
// embedded meshes).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace glovebake {

std::string base64_encode(std::span<const std::uint8_t> bytes);

/// The bytes, or nothing for text that is not padded base64 (whitespace is not allowed).
std::optional<std::vector<std::uint8_t>> base64_decode(std::string_view text);

}  // namespace glovebake
