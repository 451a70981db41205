#pragma once
// The bake pipeline as a library: glove take files → stream stage → posing → (keyframe
// reduction) → one glTF file. `glovebake bake` and `batch` only parse options and print what
// bake_takes() returns and reports.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "animation/process_take.h"
#include "bake/place_root.h"
#include "bake/prepare_take.h"
#include "core/mesh.h"
#include "exporter/write_gltf.h"
#include "posing/calibrate.h"

namespace glovebake {

/// What a bake does, as settings only (the inputs travel in BakeRequest).
struct BakeSettings {
  std::optional<CompletionMethod> method;     // absent: the model's own (apply_method)
  TakeReading reading;                        // column map, time unit
  StreamOptions stream;                       // repair, re-zero, trim, key rate, smoothing
  std::optional<std::string> rezero_example;  // absent: the example closest to pose 0
  double tolerance_mm = 0.0;                  // keyframe reduction; 0 = every frame
  /// Each animation's per-frame tables (the glove stream and the completion spread,
  /// bake/frame_tables.h) and the spread note; without them a file is about 0.14 KiB per
  /// frame smaller (an hour's: 60 MiB) and the viewer draws no sensor curves.
  bool frame_tables = true;
  /// Threads for reading, posing, key reduction and conversion (the file is the same for any
  /// count): bake uses every core, batch one per worker.
  unsigned threads = 1;
  GltfOptions gltf;
  RootSettings root;  // how BakeRequest::roots are read and synchronised
};

/// The model as a bake uses it: settings.method applied (its completion rebuilt).
HandModel apply_method(HandModel model, const BakeSettings& settings);

/// Meshes of the rig's segments, millimetres: the embedded ones (Segment::embedded_mesh) as they
/// are, the others read from their files (an empty mesh for a segment without either). Throws
/// InputError naming the mesh file.
std::vector<TriangleMesh> read_meshes(const HandRig& rig);

struct BakeRequest {
  std::vector<std::string> takes;  // glove CSV paths: one animation each, named by file stem
                                   // (a shared stem gets its folder's name: a_take, b_take)
  std::filesystem::path output;    // .glb or .gltf
  BakeSettings settings;
  /// World placement: one root file per take (the tracked forearm, place_root.h), or empty for
  /// every root at its reference pose.
  std::vector<std::string> roots;
};

/// Where a bake is, for a status line. Every stage reports when it starts (done = total = 0),
/// and the long ones as they go.
struct BakeProgress {
  enum class Stage {
    reading,   // take `take` of `takes`: reading and cleaning `subject` (its path)
    writing,   // posing (plain bake) and writing `subject` (the output): frames of all takes
    reducing,  // posing and reducing the keys of take `subject`: steps of its windows
  };
  Stage stage = Stage::reading;
  std::string subject;
  std::size_t take = 0, takes = 0;  // 1-based, for reading
  std::size_t done = 0, total = 0;  // work done and to do in this stage; total 0 = not counted
};
using BakeProgressFn = std::function<void(const BakeProgress&)>;

struct BakeResult {
  std::size_t takes = 0;
  std::size_t frames = 0;
  std::size_t keys_full = 0;  // keys without reduction
  std::size_t keys = 0;       // keys written
  std::size_t channels = 0;
  double max_reduction_error_mm = 0.0;
  std::uintmax_t bytes = 0;
  double seconds = 0.0;
  std::vector<std::string> notes;     // what the stream stage repaired or re-zeroed
  std::vector<std::string> warnings;  // out of range, unfixable stream issues, exporter's
  std::vector<std::pair<std::string, double>> stage_seconds;  // wall time per stage
};

/// Bakes request.takes into request.output with `model` (apply_method done) and its `meshes`
/// (read_meshes). A plain bake poses each block of frames as the exporter writes it (no track
/// in memory); a reduced one (tolerance_mm > 0) reduces each take's keys against the node
/// origins the file will use, posing it window by window as reduce_keys reads it (no track in
/// memory either), then writes the selected keys. `progress` (may be empty) is called from
/// the calling thread. Throws InputError / OutputError / SettingsError as the stages do and
/// writes nothing then.
BakeResult bake_takes(const HandModel& model, std::span<const TriangleMesh> meshes,
                      const BakeRequest& request, const BakeProgressFn& progress = {});

/// "12.3 KiB" / "4.5 MiB".
std::string human_bytes(std::uintmax_t bytes);

/// The one-line summary of a bake: "1 take, 480 frames, ... keys in ... channels, 1.2 MiB, 0.1 s".
std::string summary_line(const BakeResult& result);

}  // namespace glovebake
