#pragma once
// The live preview of a capture: the measured hand posed from each glove sample as it arrives,
// sent to the viewer page over the preview server (viewer/live_server.h). Capture hands over
// its records on its reader thread (on_record); a thread of the preview's own decodes them,
// poses the newest sample and publishes it, so the take never waits for the preview: a
// preview that falls behind skips to the newest sample, and a page that is slow or closed
// loses preview frames, never recorded ones.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "capture/glove_profile.h"
#include "posing/calibrate.h"
#include "viewer/live_server.h"

namespace glovebake {

struct LivePreviewOptions {
  LiveServerOptions server;  // its page, hand and hello are filled in here
  std::string title;         // the page's title: the take's name
  std::string mode;          // "capture" or "replay", shown on the page
};

struct LivePreviewStats {
  std::size_t records = 0;          // records handed over
  std::size_t dropped_records = 0;  // over the hand-over's bound: the preview was stalled
  std::size_t samples = 0;          // glove samples decoded
  std::size_t posed = 0;            // samples posed and published (the newest of each wake-up)
  LiveServerStats server;
};

class LivePreview {
 public:
  /// Builds the rest-pose hand the page loads (the model's meshes; node origins as `pose`
  /// writes them) and starts the server. InputError (profile file, /channels) when the profile
  /// has no channel for one of the model's sensors; OutputError when the server cannot listen.
  LivePreview(HandModel model, const GloveProfile& profile, LivePreviewOptions options);
  ~LivePreview();
  LivePreview(const LivePreview&) = delete;
  LivePreview& operator=(const LivePreview&) = delete;

  /// For CaptureOptions::on_record (any thread): copies the record, wakes the posing thread,
  /// returns.
  void on_record(std::uint64_t time_ns, std::span<const std::uint8_t> record);

  std::string url() const;
  LivePreviewStats stats() const;
  /// The server's arrival → written latencies since the last call (ms).
  std::vector<double> take_latencies_ms();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace glovebake
