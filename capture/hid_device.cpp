#include "capture/hid_device.h"

#include <charconv>
#include <cstdio>

namespace glovebake {

std::optional<std::uint16_t> parse_hex_id(std::string_view text) {
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X'))
    text.remove_prefix(2);
  if (text.empty() || text.size() > 4) return std::nullopt;
  unsigned value = 0;
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return static_cast<std::uint16_t>(value);
}

std::optional<std::pair<std::uint16_t, std::uint16_t>> parse_vid_pid(std::string_view text) {
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) return std::nullopt;
  auto vendor = parse_hex_id(text.substr(0, colon));
  auto product = parse_hex_id(text.substr(colon + 1));
  if (!vendor || !product) return std::nullopt;
  return std::make_pair(*vendor, *product);
}

std::string format_vid_pid(std::uint16_t vendor_id, std::uint16_t product_id) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%04x:%04x", vendor_id, product_id);
  return buffer;
}

}  // namespace glovebake
