#pragma once
// The live preview's web server: the viewer page, the hand it poses and an event stream of
// posed frames (server-sent events), on a studio network, so it lets no one in it does not
// expect (docs/viewer.md, "Live preview"). cpp-httplib stays inside live_server.cpp.
//
// publish() never waits for a client: it replaces the newest frame and wakes the streams;
// each stream sends the newest frame it has not sent, so a slow page skips frames, and a page
// that stops reading is dropped after the write timeout.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace glovebake {

struct LiveServerOptions {
  std::string bind_address = "127.0.0.1";  // anything else is reachable from the network
  int port = 0;                            // 0: a free port (tests, benches)
  std::size_t max_clients = 4;             // event streams at once; more get 503
  std::string page_html;                   // GET /
  std::string glb;                         // GET /hand.glb
  std::string hello_json;                  // the first event of every stream ("hello")
};

struct LiveServerStats {
  std::size_t published = 0;         // frames handed to publish()
  std::size_t sent = 0;              // frames written to a stream, all streams together
  std::size_t skipped = 0;           // frames a stream never sent because a newer one came
  std::size_t clients = 0;           // streams open now
  std::size_t refused_clients = 0;   // streams over max_clients (503)
  std::size_t refused_requests = 0;  // wrong Host or Origin (403)
};

class LiveServer {
 public:
  /// Listens and serves on threads of its own until destroyed. OutputError naming
  /// ADDRESS:PORT when it cannot listen there (in use, or not an address of this machine).
  explicit LiveServer(LiveServerOptions options);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  int port() const;
  /// http://ADDRESS:PORT/ (localhost's address as 127.0.0.1).
  std::string url() const;

  /// `event_json` becomes every stream's newest "pose" event. `arrival_ns` (steady clock) is
  /// when the frame's glove data arrived: the server measures arrival → written to a stream.
  void publish(std::string event_json, std::int64_t arrival_ns);

  LiveServerStats stats() const;
  /// Milliseconds from arrival to written, one per frame sent since the last call.
  std::vector<double> take_latencies_ms();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Whether `host` (a request's Host header) names this server: localhost or an IP literal,
/// with `port`; when bound to one address (not 0.0.0.0 or ::), that address or loopback.
/// Names other than localhost are refused: DNS rebinding points a name at our address.
bool is_own_host(const std::string& host, const std::string& bind_address, int port);

}  // namespace glovebake
