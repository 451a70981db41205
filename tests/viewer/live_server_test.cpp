// The live preview's server (viewer/live_server.h) on a studio network: it serves its page,
// its hand and its stream and nothing else, to its own Host and origin only, caps streams and
// request sizes, drops garbage, and never makes the publisher wait for a page.

#include "viewer/live_server.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/errors.h"
#include "tests/viewer/http_client.h"

namespace glovebake {
namespace {

using testing::get_request;
using testing::HttpConnection;

class LiveServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LiveServerOptions options;
    options.max_clients = 2;
    options.page_html = "<!doctype html><title>page</title>";
    options.glb = std::string("glTF\x02\x00\x00\x00", 8);
    options.hello_json = R"({"segments":["a"]})";
    server_ = std::make_unique<LiveServer>(options);
    host_ = "127.0.0.1:" + std::to_string(server_->port());
  }

  int status_of(const std::string& request) {
    HttpConnection connection(server_->port());
    EXPECT_TRUE(connection.connected());
    connection.send(request);
    return connection.status();
  }

  std::unique_ptr<LiveServer> server_;
  std::string host_;
};

TEST_F(LiveServerTest, ServesItsPageHandAndStreamOnly) {
  EXPECT_EQ(status_of(get_request("/", host_)), 200);
  EXPECT_EQ(status_of(get_request("/hand.glb", host_)), 200);
  for (const char* path :
       {"/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2f..%2fetc%2fpasswd",
        "/%252e%252e/etc/passwd", "/hand.glb/../../../etc/passwd", "//etc/passwd", "/etc/passwd",
        "/index.html", "/stream/../../etc/passwd", "/.%2e/.%2e/etc/passwd"}) {
    SCOPED_TRACE(path);
    HttpConnection connection(server_->port());
    connection.send(get_request(path, host_));
    EXPECT_EQ(connection.status(), 404);
    EXPECT_EQ(connection.read_until("root:").find("root:"), std::string::npos);
  }
}

TEST_F(LiveServerTest, RefusesOtherHostsAndOrigins) {
  const std::string port = std::to_string(server_->port());
  EXPECT_EQ(status_of(get_request("/", "localhost:" + port)), 200);
  EXPECT_EQ(status_of(get_request("/", "[::1]:" + port)), 200);
  // DNS rebinding: a name the attacker points at 127.0.0.1, or any other name.
  EXPECT_EQ(status_of(get_request("/", "attacker.example:" + port)), 403);
  EXPECT_EQ(status_of(get_request("/", "attacker.example")), 403);
  EXPECT_EQ(status_of(get_request("/", "127.0.0.1:1")), 403);
  EXPECT_EQ(status_of(get_request("/", "10.0.0.5:" + port)), 403);  // bound to loopback only
  EXPECT_EQ(status_of(get_request("/", "")), 403);
  EXPECT_EQ(status_of(get_request("/stream", host_, "Origin: http://attacker.example\r\n")), 403);
  EXPECT_EQ(status_of(get_request("/stream", host_, "Origin: null\r\n")), 403);
  HttpConnection own(server_->port());
  own.send(get_request("/stream", host_, "Origin: http://" + host_ + "\r\n"));
  EXPECT_EQ(own.status(), 200);
  EXPECT_NE(own.read_until("event: hello").find(R"(data: {"segments":["a"]})"), std::string::npos);
  EXPECT_EQ(server_->stats().refused_requests, 7u);
}

TEST_F(LiveServerTest, CapsStreamsAndRequestSizes) {
  HttpConnection first(server_->port()), second(server_->port());
  first.send(get_request("/stream", host_));
  second.send(get_request("/stream", host_));
  first.read_until("event: hello");
  second.read_until("event: hello");
  EXPECT_EQ(status_of(get_request("/stream", host_)), 503);
  EXPECT_EQ(server_->stats().refused_clients, 1u);
  // A request body the server would have to read: refused before it is read.
  EXPECT_EQ(
      status_of("POST / HTTP/1.1\r\nHost: " + host_ +
                "\r\nContent-Length: 100000\r\nConnection: close\r\n\r\n" + std::string(2000, 'x')),
      413);
  // A header past httplib's 8 KiB line limit.
  const int long_header =
      status_of("GET / HTTP/1.1\r\nHost: " + host_ + "\r\nX-Long: " + std::string(20000, 'a') +
                "\r\nConnection: close\r\n\r\n");
  EXPECT_TRUE(long_header == 400 || long_header == 431 || long_header == -1) << long_header;
}

TEST_F(LiveServerTest, GarbageIsDroppedAndTheStreamGoesOn) {
  HttpConnection page(server_->port());
  page.send(get_request("/stream", host_));
  page.read_until("event: hello");
  server_->publish(R"({"frame":1})", 0);
  EXPECT_NE(page.read_until(R"({"frame":1})").find(R"(data: {"frame":1})"), std::string::npos);
  for (const std::string& garbage :
       {std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11),  // a TLS hello
        std::string("GET\r\n\r\n"), std::string(5000, '\0'), std::string("HELLO WORLD\r\n\r\n")}) {
    HttpConnection bad(server_->port());
    bad.send(garbage);
    bad.read_until("\r\n\r\n", std::chrono::seconds(5));
    EXPECT_TRUE(bad.closed() || bad.received().rfind("HTTP/1.1 400", 0) == 0) << bad.received();
  }
  server_->publish(R"({"frame":2})", 0);
  EXPECT_NE(page.read_until(R"({"frame":2})").find(R"(data: {"frame":2})"), std::string::npos);
}

TEST_F(LiveServerTest, APageThatDoesNotReadNeverHoldsThePublisher) {
  // A tiny receive buffer that is never read: the server's write to it blocks, its thread only.
  HttpConnection stuck(server_->port(), 1024);
  stuck.send(get_request("/stream", host_));
  stuck.read_until("event: hello");
  const std::string frame(20000, 'x');
  constexpr int kFrames = 3000;  // 60 MB: far more than any socket buffer holds
  for (int i = 0; i < kFrames; ++i) server_->publish("\"" + frame + std::to_string(i) + "\"", 0);
  EXPECT_EQ(server_->stats().published, static_cast<std::size_t>(kFrames));
  // A page that reads gets the newest frame at once.
  HttpConnection page(server_->port());
  page.send(get_request("/stream", host_));
  const std::string newest = frame + std::to_string(kFrames - 1) + "\"";
  EXPECT_NE(page.read_until(newest).find(newest), std::string::npos);
  // While frames keep coming, the page that stopped reading is let go (its write times out):
  // its stream slot is free again.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (server_->stats().clients > 1 && std::chrono::steady_clock::now() < give_up) {
    server_->publish("\"" + frame + "\"", 0);
    page.drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(server_->stats().clients, 1u);
  EXPECT_FALSE(page.closed());
}

TEST(LiveServer, APortInUseIsAnOutputErrorNamingIt) {
  LiveServer first(LiveServerOptions{});
  LiveServerOptions options;
  options.port = first.port();
  const std::string where = "127.0.0.1:" + std::to_string(first.port());
  EXPECT_THROW(
      {
        try {
          LiveServer second(options);
        } catch (const OutputError& e) {
          EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
          throw;
        }
      },
      OutputError);
}

TEST(IsOwnHost, LoopbackAnyAndOneAddress) {
  EXPECT_TRUE(is_own_host("127.0.0.1:80", "127.0.0.1", 80));
  EXPECT_TRUE(is_own_host("localhost:80", "127.0.0.1", 80));
  EXPECT_FALSE(is_own_host("localhost", "127.0.0.1", 80));
  EXPECT_FALSE(is_own_host("192.168.1.5:80", "127.0.0.1", 80));
  EXPECT_TRUE(is_own_host("192.168.1.5:80", "0.0.0.0", 80));  // any address: any IP literal
  EXPECT_FALSE(is_own_host("studio-pc:80", "0.0.0.0", 80));   // never a name but localhost
  EXPECT_TRUE(is_own_host("192.168.1.5:80", "192.168.1.5", 80));
  EXPECT_TRUE(is_own_host("127.0.0.1:80", "192.168.1.5", 80));
  EXPECT_FALSE(is_own_host("192.168.1.6:80", "192.168.1.5", 80));
  EXPECT_TRUE(is_own_host("[::1]:80", "::", 80));
  EXPECT_FALSE(is_own_host("[::1:80", "::", 80));
  EXPECT_FALSE(is_own_host("127.0.0.1:080", "127.0.0.1", 80));
}

}  // namespace
}  // namespace glovebake
