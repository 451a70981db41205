#include "core/hand_template.h"

#include <array>

namespace glovebake {
namespace {

constexpr std::array<TemplateSegment, 18> kSegments = {{
    {"forearm", "", ""},
    {"palm", "forearm", "wrist_flex"},
    {"palm_ulnar", "palm", "palm_arch"},
    {"thumb_meta", "palm", "thumb_roll"},
    {"thumb_prox", "thumb_meta", "thumb_mcp"},
    {"thumb_dist", "thumb_prox", "thumb_ip"},
    {"index_prox", "palm", "index_mcp"},
    {"index_mid", "index_prox", "index_pip"},
    {"index_dist", "index_mid", "index_pip"},
    {"middle_prox", "palm", "middle_mcp"},
    {"middle_mid", "middle_prox", "middle_pip"},
    {"middle_dist", "middle_mid", "middle_pip"},
    {"ring_prox", "palm_ulnar", "ring_mcp"},
    {"ring_mid", "ring_prox", "ring_pip"},
    {"ring_dist", "ring_mid", "ring_pip"},
    {"little_prox", "palm_ulnar", "little_mcp"},
    {"little_mid", "little_prox", "little_pip"},
    {"little_dist", "little_mid", "little_pip"},
}};

constexpr std::array<std::string_view, 18> kSensors = {
    "thumb_roll", "thumb_mcp",       "thumb_ip",         "index_mcp",       "index_pip",
    "middle_mcp", "middle_pip",      "ring_mcp",         "ring_pip",        "little_mcp",
    "little_pip", "thumb_index_abd", "index_middle_abd", "middle_ring_abd", "ring_little_abd",
    "palm_arch",  "wrist_flex",      "wrist_abd",
};

}  // namespace

std::span<const TemplateSegment> template_segments() { return kSegments; }
std::span<const std::string_view> template_sensors() { return kSensors; }

}  // namespace glovebake
