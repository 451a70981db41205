#include "viewer/live_server.h"

#include <arpa/inet.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "core/errors.h"

namespace glovebake {
namespace {

using Clock = std::chrono::steady_clock;

constexpr auto kKeepAlive = std::chrono::seconds(1);  // a comment line: finds closed pages
constexpr std::size_t kMaxRequestBody = 1024;         // the server takes no uploads

bool is_ip_literal(const std::string& text) {
  unsigned char buffer[16];
  return inet_pton(AF_INET, text.c_str(), buffer) == 1 ||
         inet_pton(AF_INET6, text.c_str(), buffer) == 1;
}

bool is_loopback(const std::string& address) {
  return address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

bool is_any_address(const std::string& address) {
  return address == "0.0.0.0" || address == "::" || address.empty();
}

long long now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool is_own_host(const std::string& host, const std::string& bind_address, int port) {
  // host:port, or [v6]:port.
  std::string name;
  std::string port_text;
  if (!host.empty() && host.front() == '[') {
    const auto close = host.find(']');
    if (close == std::string::npos || close + 1 >= host.size() || host[close + 1] != ':')
      return false;
    name = host.substr(1, close - 1);
    port_text = host.substr(close + 2);
  } else {
    const auto colon = host.rfind(':');
    if (colon == std::string::npos) return false;
    name = host.substr(0, colon);
    port_text = host.substr(colon + 1);
  }
  if (port_text != std::to_string(port)) return false;
  if (name != "localhost" && !is_ip_literal(name)) return false;
  if (is_any_address(bind_address)) return true;
  if (is_loopback(bind_address)) return is_loopback(name);
  return name == bind_address || is_loopback(name);
}

struct LiveServer::State {
  LiveServerOptions options;
  httplib::Server server;
  std::thread thread;
  int port = 0;

  mutable std::mutex mutex;
  std::condition_variable fresh;
  std::string frame;  // the newest "pose" event, whole
  std::uint64_t sequence = 0;
  std::int64_t arrival_ns = 0;
  bool stopping = false;
  LiveServerStats stats;
  std::vector<double> latencies_ms;
  std::atomic<std::size_t> clients{0};

  void serve_stream(httplib::Response& response);
};

void LiveServer::State::serve_stream(httplib::Response& response) {
  // Counted when the request is taken, so a burst of connections cannot get past the cap.
  if (clients.fetch_add(1) >= options.max_clients) {
    clients.fetch_sub(1);
    std::lock_guard lock(mutex);
    ++stats.refused_clients;
    response.status = 503;
    response.set_content(
        "too many preview pages open (at most " + std::to_string(options.max_clients) + ")\n",
        "text/plain");
    return;
  }
  struct Client {
    bool hello_sent = false;
    std::uint64_t sequence = 0;
  };
  auto client = std::make_shared<Client>();
  {
    std::lock_guard lock(mutex);
    client->sequence = sequence == 0 ? 0 : sequence - 1;  // a new page gets the newest frame
  }
  response.set_header("Cache-Control", "no-store");
  response.set_chunked_content_provider(
      "text/event-stream",
      [this, client](std::size_t, httplib::DataSink& sink) {
        if (!client->hello_sent) {
          client->hello_sent = true;
          const std::string hello = "event: hello\ndata: " + options.hello_json + "\n\n";
          return sink.write(hello.data(), hello.size());
        }
        std::unique_lock lock(mutex);
        fresh.wait_for(lock, kKeepAlive, [&] { return stopping || sequence > client->sequence; });
        if (stopping) {
          lock.unlock();
          sink.done();
          return true;
        }
        if (sequence == client->sequence) {
          lock.unlock();
          return sink.write(": alive\n\n", 10);
        }
        const std::string event = frame;
        const std::int64_t arrival = arrival_ns;
        stats.skipped += sequence - client->sequence - 1;
        client->sequence = sequence;
        lock.unlock();
        if (!sink.write(event.data(), event.size())) return false;
        const double ms = static_cast<double>(now_ns() - arrival) / 1e6;
        lock.lock();
        ++stats.sent;
        if (latencies_ms.size() < 1'000'000) latencies_ms.push_back(ms);
        return true;
      },
      [this](bool) { clients.fetch_sub(1); });
}

LiveServer::LiveServer(LiveServerOptions options) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.options = std::move(options);
  const std::size_t threads = s.options.max_clients + 4;  // streams, plus page and refusals
  s.server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  s.server.set_payload_max_length(kMaxRequestBody);
  s.server.set_read_timeout(2, 0);   // a client that sends half a request is let go
  s.server.set_write_timeout(2, 0);  // a page that stops reading is dropped
  s.server.set_keep_alive_max_count(20);
  // Not httplib's default SO_REUSEPORT: a second server on the port would share its
  // connections instead of being refused.
  s.server.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });

  s.server.set_pre_routing_handler(
      [&s](const httplib::Request& request, httplib::Response& response) {
        const std::string host = request.get_header_value("Host");
        const std::string origin = request.get_header_value("Origin");
        const bool own = is_own_host(host, s.options.bind_address, s.port);
        // A browser names the page's origin on cross-origin requests: only our own may stream.
        const bool origin_ok = origin.empty() || origin == "http://" + host;
        if (own && origin_ok) return httplib::Server::HandlerResponse::Unhandled;
        {
          std::lock_guard lock(s.mutex);
          ++s.stats.refused_requests;
        }
        response.status = 403;
        response.set_content(own ? "refused: another site's page\n" : "refused: unknown Host\n",
                             "text/plain");
        return httplib::Server::HandlerResponse::Handled;
      });
  s.server.Get("/", [&s](const httplib::Request&, httplib::Response& response) {
    response.set_header("Cache-Control", "no-store");
    response.set_content(s.options.page_html, "text/html; charset=utf-8");
  });
  s.server.Get("/hand.glb", [&s](const httplib::Request&, httplib::Response& response) {
    response.set_content(s.options.glb, "model/gltf-binary");
  });
  s.server.Get("/stream", [&s](const httplib::Request&, httplib::Response& response) {
    s.serve_stream(response);
  });
  s.server.set_error_handler([](const httplib::Request&, httplib::Response& response) {
    if (response.body.empty()) response.set_content("not found\n", "text/plain");
  });

  const std::string where = s.options.bind_address + ":" + std::to_string(s.options.port);
  if (s.options.port == 0) {
    s.port = s.server.bind_to_any_port(s.options.bind_address);
    if (s.port < 0) s.port = 0;
  } else if (s.server.bind_to_port(s.options.bind_address, s.options.port)) {
    s.port = s.options.port;
  }
  if (s.port == 0)
    throw OutputError(where,
                      "cannot listen there (the port is in use, or the address is not "
                      "one of this machine's)");
  s.thread = std::thread([&s] { s.server.listen_after_bind(); });
  // stop() only stops a server that runs: the destructor must not come before it does.
  while (!s.server.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

LiveServer::~LiveServer() {
  State& s = *state_;
  {
    std::lock_guard lock(s.mutex);
    s.stopping = true;
  }
  s.fresh.notify_all();
  s.server.stop();
  if (s.thread.joinable()) s.thread.join();
}

int LiveServer::port() const { return state_->port; }

std::string LiveServer::url() const {
  const std::string& address = state_->options.bind_address;
  const std::string host = address.find(':') != std::string::npos ? "[" + address + "]" : address;
  return "http://" + host + ":" + std::to_string(state_->port) + "/";
}

void LiveServer::publish(std::string event_json, std::int64_t arrival_ns) {
  State& s = *state_;
  std::string event = "event: pose\ndata: " + event_json + "\n\n";
  {
    std::lock_guard lock(s.mutex);
    s.frame.swap(event);
    ++s.sequence;
    s.arrival_ns = arrival_ns;
    ++s.stats.published;
  }
  s.fresh.notify_all();
}

LiveServerStats LiveServer::stats() const {
  std::lock_guard lock(state_->mutex);
  LiveServerStats stats = state_->stats;
  stats.clients = state_->clients.load();
  return stats;
}

std::vector<double> LiveServer::take_latencies_ms() {
  std::lock_guard lock(state_->mutex);
  std::vector<double> out;
  out.swap(state_->latencies_ms);
  return out;
}

}  // namespace glovebake
