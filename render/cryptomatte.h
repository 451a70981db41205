#pragma once
// Cryptomatte (Psyop's open ID-matte standard, read by Nuke, Natron, Fusion and Blender): the
// IDs of names and the header a compositor decodes them with.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace glovebake {

/// MurmurHash3_x86_32 of `bytes`, seed 0.
std::uint32_t murmur3_32(std::string_view bytes);

/// The standard's pixel value for a name: murmur3_32's bits as a float, the exponent clamped to
/// [1, 254] so that no ID is a NaN, an infinity or a denormal.
float cryptomatte_id(std::string_view name);

/// The header of one Cryptomatte (layers <type_name>00, 01, ...): `key` (the first 7 hex digits
/// of murmur3_32(type_name), as Blender chooses it) and the attributes
/// cryptomatte/<key>/{name, hash, conversion, manifest}, the manifest a JSON object
/// {"<name>": "<8 hex digits of the ID's bits>"} in the order of `names`.
struct CryptomatteHeader {
  std::string key;
  std::vector<std::pair<std::string, std::string>> attributes;
};
CryptomatteHeader cryptomatte_header(const std::string& type_name,
                                     std::span<const std::string> names);

}  // namespace glovebake
