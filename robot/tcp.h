// TCP over POSIX sockets with a timeout on every blocking call: what the robot clients and the
// controller emulator talk through. IPv4; loopback for the emulator and the tests.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace robot::tcp {

/// A socket failure (refused, reset, closed by the peer); the message names the peer.
class SocketError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A call that did not complete in its time.
class Timeout : public SocketError {
 public:
  using SocketError::SocketError;
};

/// A connected stream socket (move-only; closed on destruction).
class Connection {
 public:
  Connection() = default;
  Connection(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {}
  ~Connection();
  Connection(Connection&& o) noexcept;
  Connection& operator=(Connection&& o) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Connects to host:port (a dotted IPv4 address or "localhost") within timeout_s.
  static Connection connect(const std::string& host, int port, double timeout_s);

  bool open() const { return fd_ >= 0; }
  const std::string& peer() const { return peer_; }
  /// Sends every byte within timeout_s (SocketError on a closed peer, Timeout).
  void send(const std::string& bytes, double timeout_s);
  /// Waits up to timeout_s for bytes and returns what arrived (at most max_bytes). Timeout
  /// when nothing came; SocketError when the peer closed the connection.
  std::string receive(double timeout_s, size_t max_bytes = 65536);
  /// Like receive, but returns "" instead of throwing Timeout.
  std::string poll(double timeout_s, size_t max_bytes = 65536);
  /// Shuts both directions down and closes.
  void close();

 private:
  int fd_ = -1;
  std::string peer_;
};

/// A listening socket on 127.0.0.1 (port 0: any free port).
class Listener {
 public:
  Listener() = default;
  explicit Listener(int port);
  ~Listener();
  Listener(Listener&& o) noexcept;
  Listener& operator=(Listener&& o) noexcept;
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  int port() const { return port_; }
  /// The next connection, or a closed Connection when none came within timeout_s.
  Connection accept(double timeout_s);
  void close();

 private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace robot::tcp
