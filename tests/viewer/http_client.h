#pragma once
// A raw HTTP/1.1 client over a TCP socket for the preview server's tests: requests written
// byte for byte (paths as they are, any Host, garbage), answers read as they come.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>

namespace glovebake::testing {

class HttpConnection {
 public:
  explicit HttpConnection(int port, int receive_buffer = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer > 0)
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~HttpConnection() { ::close(fd_); }
  HttpConnection(const HttpConnection&) = delete;
  HttpConnection& operator=(const HttpConnection&) = delete;

  bool connected() const { return connected_; }

  bool send(const std::string& bytes) {
    return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(bytes.size());
  }

  /// Reads until `until` appears in what was read, the peer closes, or `bound` passes.
  /// Returns everything read so far on this connection.
  const std::string& read_until(const std::string& until,
                                std::chrono::milliseconds bound = std::chrono::seconds(10)) {
    const auto give_up = std::chrono::steady_clock::now() + bound;
    while (received_.find(until) == std::string::npos && !closed_) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          give_up - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) != 1) break;
      char buffer[8192];
      const ssize_t got = ::recv(fd_, buffer, sizeof buffer, 0);
      if (got <= 0) {
        closed_ = true;
        break;
      }
      received_.append(buffer, static_cast<std::size_t>(got));
    }
    return received_;
  }

  /// Reads what has arrived, without waiting, and forgets it (a page that keeps up).
  void drain() {
    char buffer[65536];
    while (!closed_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) != 1) return;
      const ssize_t got = ::recv(fd_, buffer, sizeof buffer, 0);
      if (got <= 0) closed_ = true;
    }
  }

  bool closed() const { return closed_; }
  const std::string& received() const { return received_; }

  /// The status code of the first answer ("HTTP/1.1 404 ..."), or -1.
  int status() {
    read_until("\r\n");
    if (received_.rfind("HTTP/1.1 ", 0) != 0 || received_.size() < 12) return -1;
    return std::stoi(received_.substr(9, 3));
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  bool closed_ = false;
  std::string received_;
};

/// "GET PATH HTTP/1.1" with Host (when not empty) and extra header lines.
inline std::string get_request(const std::string& path, const std::string& host,
                               const std::string& headers = "") {
  std::string request = "GET " + path + " HTTP/1.1\r\n";
  if (!host.empty()) request += "Host: " + host + "\r\n";
  return request + headers + "Connection: close\r\n\r\n";
}

}  // namespace glovebake::testing
