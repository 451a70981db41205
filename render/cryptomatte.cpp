#include "render/cryptomatte.h"

#include <bit>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace glovebake {
namespace {

std::uint32_t rotl(std::uint32_t x, int r) { return (x << r) | (x >> (32 - r)); }

std::string hex8(std::uint32_t bits) {
  char text[9];
  std::snprintf(text, sizeof text, "%08x", bits);
  return text;
}

}  // namespace

std::uint32_t murmur3_32(std::string_view bytes) {
  constexpr std::uint32_t c1 = 0xcc9e2d51, c2 = 0x1b873593;
  const std::size_t blocks = bytes.size() / 4;
  std::uint32_t h = 0;
  const auto byte = [&](std::size_t i) { return std::uint32_t(std::uint8_t(bytes[i])); };
  for (std::size_t b = 0; b < blocks; ++b) {
    // Little-endian words, whatever the machine.
    std::uint32_t k =
        byte(4 * b) | byte(4 * b + 1) << 8 | byte(4 * b + 2) << 16 | byte(4 * b + 3) << 24;
    k = rotl(k * c1, 15) * c2;
    h = rotl(h ^ k, 13) * 5 + 0xe6546b64;
  }
  std::uint32_t k = 0;
  const std::size_t tail = 4 * blocks;
  switch (bytes.size() & 3) {
    case 3:
      k ^= byte(tail + 2) << 16;
      [[fallthrough]];
    case 2:
      k ^= byte(tail + 1) << 8;
      [[fallthrough]];
    case 1:
      k ^= byte(tail);
      h ^= rotl(k * c1, 15) * c2;
  }
  h ^= std::uint32_t(bytes.size());
  h ^= h >> 16;
  h *= 0x85ebca6b;
  h ^= h >> 13;
  h *= 0xc2b2ae35;
  h ^= h >> 16;
  return h;
}

float cryptomatte_id(std::string_view name) {
  const std::uint32_t hash = murmur3_32(name);
  std::uint32_t exponent = (hash >> 23) & 0xffu;
  exponent = exponent < 1 ? 1 : exponent > 254 ? 254 : exponent;
  return std::bit_cast<float>((hash & 0x807fffffu) | exponent << 23);
}

CryptomatteHeader cryptomatte_header(const std::string& type_name,
                                     std::span<const std::string> names) {
  CryptomatteHeader header;
  header.key = hex8(murmur3_32(type_name)).substr(0, 7);
  nlohmann::ordered_json manifest = nlohmann::ordered_json::object();
  for (const std::string& name : names)
    manifest[name] = hex8(std::bit_cast<std::uint32_t>(cryptomatte_id(name)));
  const std::string prefix = "cryptomatte/" + header.key + "/";
  header.attributes = {{prefix + "name", type_name},
                       {prefix + "hash", "MurmurHash3_32"},
                       {prefix + "conversion", "uint32_to_float32"},
                       {prefix + "manifest", manifest.dump()}};
  return header;
}

}  // namespace glovebake
