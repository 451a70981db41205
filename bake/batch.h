#pragma once
// Batch bakes: every take of a folder or glob into its own file (or, with render, its own folder
// of frames), in parallel and resumably. A take whose output is newer than the take and the
// model, made with the same settings (the folder's batch-report.json), is skipped; a take that
// fails is reported and the others go on.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bake/bake_takes.h"
#include "bake/render_take.h"
#include "core/version.h"

namespace glovebake {

inline constexpr const char* kBatchReportFormat = "glovebake-batch-report/1";

/// The takes a file (itself), a folder (its *.csv, not recursive) or a glob pattern names,
/// sorted. InputError when it names none.
std::vector<std::string> find_takes(const std::string& where);

/// The root file of `take` in `root_dir`: <stem>.trc, .c3d or .csv, the first that exists and
/// is not the take itself; InputError naming the candidates when there is none.
std::string find_root_file(const std::filesystem::path& root_dir, const std::string& take);

/// `batch --render`: every take rendered as `render` does (bake/render_take.h), into
/// <out_dir>/<stem>/<stem>.<frame>.exr, instead of baked. No plate: plates are per take.
struct BatchRender {
  StudioCamera camera;
  RenderSettings render;
  std::optional<FrameRange> frames;  // absent: every frame of each take
  bool preview = false;              // also <stem>.<frame>.png over grey
};

/// " --render --frames A:B:STEP --spp N --preview" (the parts that apply): how a report's
/// settings name a render (the options in canonical form, as BatchRequest::signature names the
/// others).
std::string render_signature(const BatchRender& render);

/// "A:B:STEP".
std::string frame_range_text(const FrameRange& range);

struct BatchRequest {
  std::string model_path;          // recorded in the report; its time stamp decides up to date
  std::vector<std::string> takes;  // find_takes
  std::filesystem::path out_dir;   // created if missing; outputs are <out_dir>/<stem><extension>
  std::string extension = ".glb";  // .glb or .gltf
  unsigned jobs = 1;               // workers, one take each at a time
  bool force = false;              // bake every take, up to date or not
  BakeSettings settings;           // each take's bake (settings.threads per worker)
  /// World placement: each take's root file is <root_dir>/<stem>.trc, .c3d or .csv (the first
  /// that exists; settings.root reads it). Empty: roots at the reference pose.
  std::filesystem::path root_dir;
  /// The settings as given, compared with the previous report's: other settings → bake again.
  /// Without the render's: settings_signature adds those.
  std::string signature;
  /// Where the report goes (and the previous one is read from); empty: <out_dir>/batch-report.json.
  /// A farm task writes its own part (bake/farm.h).
  std::filesystem::path report;
  std::optional<BatchRender> render;  // render instead of bake
  /// Other files the settings name (--camera, --columns, --root-transform): an output older
  /// than one of them is made again.
  std::vector<std::string> inputs;
};

/// What the report records as the request's settings: signature, then render_signature.
std::string settings_signature(const BatchRequest& request);

/// One take of a batch, as the report lists it.
struct BatchEntry {
  std::string take;
  std::string root;                // its root file (BatchRequest::root_dir), or empty
  std::string output;              // the baked file, or the folder of rendered frames
  std::string status = "pending";  // pending, ok, up to date, failed
  std::string error;
  /// frames, keys, keys_full, bytes, seconds, max_reduction_error_mm, notes, warnings of the
  /// bake that made the output (kept from the previous report for an up-to-date take).
  std::vector<std::string> notes, warnings;
  std::size_t frames = 0, keys = 0, keys_full = 0;
  std::uintmax_t bytes = 0;
  double seconds = 0.0, max_reduction_error_mm = 0.0;
  /// A render: the frames it wrote, "A:B:STEP" (frames = how many); empty for a bake.
  std::string frame_range;
};

/// A batch-report.json as read back: the model and settings it was baked with, and its takes
/// (status, error, and for a baked or up-to-date take its figures).
struct BatchReport {
  std::string model;
  std::string settings;
  std::vector<BatchEntry> takes;
  std::string program;  // kProgramVersion of the run that wrote it (empty in older reports)
};

/// Writes `report` to `path` atomically (format kBatchReportFormat, program kProgramVersion of
/// this build, whatever report.program says).
void write_batch_report(const std::filesystem::path& path, const BatchReport& report);

/// Throws InputError naming the file and the JSON pointer of what is missing or of the wrong
/// kind (a file that is not kBatchReportFormat included).
BatchReport read_batch_report(const std::filesystem::path& path);

/// What a batch tells as it goes, from the worker that finished a take (under a lock: one
/// call at a time). `started`: once, before any bake, with the entries marked up to date.
struct BatchEvents {
  std::function<void(std::span<const BatchEntry> entries, std::size_t to_bake, unsigned workers)>
      started;
  std::function<void(const BatchEntry& entry, std::size_t finished, std::size_t failed,
                     std::size_t to_bake, double eta_s)>
      finished;                                             // eta_s < 0 when not known yet
  std::function<void(const std::string& warning)> warning;  // e.g. an unreadable old report
};

struct BatchResult {
  std::vector<BatchEntry> entries;  // one per take, in request order
  std::size_t baked = 0, up_to_date = 0, failed = 0;
  std::filesystem::path report;
  double seconds = 0.0;
};

/// Runs the batch, writing <out_dir>/batch-report.json after every take (so an interrupted
/// batch resumes where it stopped). InputError for two takes with the same output name;
/// OutputError when the folder or the final report cannot be written. A take's own errors are
/// in its entry, never thrown.
BatchResult run_batch(const HandModel& model, std::span<const TriangleMesh> meshes,
                      const BatchRequest& request, const BatchEvents& events = {});

/// One entry per take of `request`, pending: take, root file (when root_dir is given and one
/// is found), output. InputError for two takes with the same output name.
std::vector<BatchEntry> batch_entries(const BatchRequest& request);

/// Per take of `request`, whether run_batch would skip it as up to date (the same rule, the same
/// previous report). `recorded` (may be empty): how the report names this machine's paths — a
/// farm task's part holds them as the farm's nodes saw them. InputError as run_batch for two
/// takes with the same output name.
std::vector<bool> up_to_date_takes(
    const BatchRequest& request, const BatchEvents& events = {},
    const std::function<std::string(const std::string&)>& recorded = {});

}  // namespace glovebake
