#include "core/grasp_library.h"

namespace glovebake {
namespace {

constexpr std::array<std::string_view, kGraspJointCount> kJoints = {
    "palm",       "palm_ulnar",  "thumb_meta",  "thumb_prox", "thumb_dist",
    "index_prox", "index_mid",   "middle_prox", "middle_mid", "ring_prox",
    "ring_mid",   "little_prox", "little_mid",
};

// clang-format off
//   wrist, arch | thumb roll, mcp, ip | index mcp, pip | middle | ring | little
constexpr ReferenceGrasp kGrasps[] = {
    {"flat_hand", "no object: the hand flat on a table, fingers together",
     {  0,  0,   0,   0,   0,    0,   0,    0,   0,    0,   0,    0,   0}},
    {"spread_hand", "no object: fingers spread wide and bent back, wrist extended",
     {-25,  0,   0,  -5, -10,  -10,   2,  -12,   0,  -10,   2,   -5,   3}},
    {"fist", "no object: a firm fist, thumb over the middle phalanges",
     { 10, 20,  40,  45,  50,   85, 100,   88, 102,   90,  98,   92,  95}},
    {"cylinder_30_power", "cylinder, 30 mm diameter, whole-hand grip",
     { 10, 15,  50,  35,  40,   65,  90,   70,  92,   72,  90,   75,  85}},
    {"cylinder_50_power", "cylinder, 50 mm diameter, whole-hand grip",
     {  5, 12,  45,  25,  30,   50,  70,   55,  72,   58,  70,   62,  68}},
    {"cylinder_80_power", "cylinder, 80 mm diameter, whole-hand grip, thumb abducted",
     {  0,  8,  35,  15,  20,   35,  45,   38,  48,   40,  45,   42,  42}},
    {"sphere_40", "ball, 40 mm diameter, fingertips around it",
     { 15, 14,  55,  30,  35,   45,  55,   48,  60,   50,  58,   52,  55}},
    {"sphere_70", "ball, 70 mm diameter, fingers spread around it, palm arched",
     {  5, 18,  45,  15,  20,   30,  35,   32,  38,   34,  36,   36,  32}},
    {"disk_100", "disk, 100 mm diameter (a jar lid), held from above by the rim",
     {-20, 10,  30,   5,  10,   20,  20,   18,  22,   20,  22,   22,  20}},
    {"pinch_small", "a 10 mm cube between the thumb tip and the index tip",
     { 10,  5,  55,  25,  15,   50,  65,   35,  50,   40,  55,   45,  55}},
    {"tripod", "a pen-sized cylinder between the thumb, index and middle tips",
     {  5,  6,  50,  22,  12,   45,  50,   50,  45,   55,  70,   60,  75}},
    {"lateral_pinch", "a key or a card, thumb pad against the side of the bent index",
     {  0,  8,  15,  20,  35,   55,  80,   65,  90,   70,  90,   75,  88}},
    {"hook", "a bag handle hanging from the bent fingers, thumb relaxed",
     {-30, 10,   5,   0,   5,   10,  85,   12,  88,   15,  85,   18,  80}},
    {"plate_pinch", "a book or plate edge, straight fingers against the thumb",
     { 10,  5,  55,  10,   5,   45,  10,   48,  10,   50,  12,   52,  15}},
    {"pen_grip", "a pen held to write: thumb, index and middle, ring and little curled",
     { 30,  8,  50,  20,  10,   40,  40,   45,  55,   65,  85,   70,  90}},
    {"ring_grip", "a ring of thumb and index (the OK sign), other fingers loose",
     {  0,  4,  55,  20,  30,   55,  60,   20,  25,   15,  20,   12,  15}},
    {"cylinder_20_power", "cylinder, 20 mm diameter (a marker pen), whole-hand grip",
     { 10, 18,  50,  40,  45,   75,  98,   78, 100,   80,  96,   82,  90}},
    {"cylinder_40_power", "cylinder, 40 mm diameter, whole-hand grip",
     {  8, 14,  48,  30,  35,   58,  80,   62,  82,   65,  80,   68,  76}},
    {"cylinder_65_power", "cylinder, 65 mm diameter (a drinks can), whole-hand grip",
     {  3, 10,  40,  20,  25,   42,  58,   46,  60,   49,  58,   52,  55}},
    {"cylinder_100_power", "cylinder, 100 mm diameter, fingers and thumb wrapped part way",
     {  0,  6,  30,  10,  15,   28,  35,   30,  38,   32,  36,   34,  34}},
    {"point", "no object: the index straight, the other fingers in a fist, thumb over them",
     {  0, 15,  40,  40,  45,    5,   5,   85, 100,   88,  98,   90,  95}},
    {"thumb_across", "no object: straight fingers, the thumb tip at the little finger's base",
     {  0, 20,  70,  50,  40,    0,   0,    0,   0,    0,   0,    0,   0}},
    {"wrist_flexed", "no object: the flat hand, wrist bent toward the palm as far as it goes",
     { 60,  0,   0,   0,   0,    0,   0,    0,   0,    0,   0,    0,   0}},
    {"wrist_extended", "no object: the flat hand, wrist bent back as far as it goes",
     {-50,  0,   0,   0,   0,    0,   0,    0,   0,    0,   0,    0,   0}},
};
// clang-format on

}  // namespace

std::span<const std::string_view, kGraspJointCount> grasp_joints() { return kJoints; }
std::span<const ReferenceGrasp> reference_grasps() { return kGrasps; }

}  // namespace glovebake
