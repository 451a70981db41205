#pragma once
// A posture session folder to a posture examples manifest (`glovebake examples`): each grasp's
// glove hold `<grasp>.glove.csv` paired with its marker capture `<grasp>.trc|.c3d|.csv`, and
// the steadiest window of each (bake/steady_window.h).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "bake/steady_window.h"
#include "core/errors.h"
#include "exporter/write_examples.h"
#include "importers/read_glove_csv.h"

namespace glovebake {

struct ExamplesRequest {
  std::filesystem::path session_dir;
  std::filesystem::path output;  // the manifest to write; its paths are relative to its folder
  /// The rig: its sensors must be in every hold and its marker labels in every capture, and only
  /// they are judged. Empty: every column of a hold and every label of a capture, and the
  /// manifest names "hand.json" beside the output (the file `glovebake rig -o` writes).
  std::filesystem::path hand;
  double hold_s = 1.0;               // the window's length in both sessions, seconds
  double max_motion_mm = 3.0;        // marker motion (marker_motion) allowed in the window:
                                     // a still hand sways 1-2 mm at the fingertips
  double motion_smoothing_s = 0.1;   // marker_motion's running mean
  std::filesystem::path columns;     // a column map for the holds; empty: none
  TimeUnit time_unit = TimeUnit::s;  // the holds' time column (never guessed)
  bool time_unit_given = false;      // write it into the manifest
};

/// One grasp as chosen.
struct GraspWindows {
  std::string name;
  std::filesystem::path glove, markers;
  std::size_t glove_rows = 0;
  GloveWindow glove_window;
  std::string range_sensor;  // the sensor of glove_window.max_range
  std::size_t marker_rows = 0;
  double marker_rate_hz = 0.0;
  long first_frame = 0, last_frame = 0;  // the window, numbered as the file numbers its frames
  MarkerMotion motion;
  std::string motion_marker;
  long motion_frame = 0;  // numbered as the file does
};

struct ExamplesResult {
  std::vector<GraspWindows> grasps;  // by name
  /// Every problem found, each naming its file and place (grasps without a partner, holds
  /// shorter than the window, markers never present, holds that moved, unreadable files). The
  /// manifest may be written only when there is none.
  std::vector<InputError> problems;
  ExamplesManifest manifest;
};

/// Reads the folder (not its subfolders; files of other kinds are ignored) and chooses the
/// windows. Throws InputError only when the folder itself cannot be read or holds no grasp.
ExamplesResult collect_examples(const ExamplesRequest& request);

}  // namespace glovebake
