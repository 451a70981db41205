#pragma once
// One bake: glove take files → stream stage → posing → key reduction → one glTF file. Shared
// by `bake` (one file, any number of takes) and `batch` (one file per take, in parallel).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "animation/process_take.h"
#include "cli/args.h"
#include "core/mesh.h"
#include "exporter/write_gltf.h"
#include "posing/calibrate.h"

namespace glovebake::cli {

struct BakeSettings {
  std::optional<CompletionMethod> method;  // absent: the model's own
  StreamOptions stream;
  std::optional<std::string> rezero_example;  // absent: the example closest to pose 0
  double tolerance_mm = 0.0;                  // keyframe reduction; 0 = every frame
  unsigned pose_threads = 1;  // pose_take's threads: bake uses every core, batch one per worker
  GltfOptions gltf;
  /// The options as given, in a canonical order: batch compares it to tell whether an output
  /// is up to date.
  std::string signature;
};

/// Reads the stream and method options (kStreamOptionsUsage): what predict takes.
BakeSettings read_stream_settings(Args& args);
/// Reads every bake option (kStreamOptionsUsage and kBakeOptionsUsage).
BakeSettings read_bake_settings(Args& args);

/// Option lines of the usage texts: the stream stage (bake, batch, predict) and the output.
extern const char* const kStreamOptionsUsage;
extern const char* const kBakeOptionsUsage;

/// The model as a bake uses it: --method applied.
HandModel model_for(HandModel model, const BakeSettings& settings);

/// Meshes of the rig's segments (empty mesh for a segment without a mesh path).
std::vector<TriangleMesh> read_meshes(const HandRig& rig);

/// One take read and through the stream stage, with what it found to say.
struct PreparedTake {
  std::string name;  // the file stem: the animation's name
  ProcessedTake take;
  std::vector<std::string> notes;     // repairs, re-zero offsets
  std::vector<std::string> warnings;  // unrepaired stream issues, values outside the examples
};

/// Reads `path` for `model` and runs the stream stage of `settings` on it.
PreparedTake prepare_take(const HandModel& model, const std::string& path,
                          const BakeSettings& settings);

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
  std::vector<std::pair<std::string, double>> stage_seconds;  // for --timings
};

/// Bakes `takes` (CSV paths) into `out`. `progress` (may be empty) is told what happens.
/// Throws InputError / OutputError as the stages do; writes nothing on error.
BakeResult bake_takes(const HandModel& model, const std::vector<TriangleMesh>& meshes,
                      const std::vector<std::string>& takes, const std::filesystem::path& out,
                      const BakeSettings& settings,
                      const std::function<void(const std::string&)>& progress = {});

/// "12.3 KiB" / "4.5 MiB".
std::string human_bytes(std::uintmax_t bytes);

/// The one-line summary `bake` prints, without the leading "wrote OUT: ".
std::string summary_line(const BakeResult& result);

}  // namespace glovebake::cli
