#include "robot/tcp.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace robot::tcp {
namespace {

std::string errnoText() { return std::strerror(errno); }

int toMs(double s) { return s <= 0 ? 0 : static_cast<int>(s * 1000.0 + 0.999); }

// Waits for `events` on fd; false on timeout.
bool waitFor(int fd, short events, double timeout_s) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, toMs(timeout_s));
    if (r > 0) return true;
    if (r == 0) return false;
    if (errno != EINTR) throw SocketError(std::string("poll: ") + errnoText());
  }
}

sockaddr_in address(const std::string& host, int port) {
  if (port < 1 || port > 65535) throw SocketError("port " + std::to_string(port) + " is out of 1..65535");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  const std::string h = host == "localhost" ? "127.0.0.1" : host;
  if (::inet_pton(AF_INET, h.c_str(), &a.sin_addr) != 1)
    throw SocketError("'" + host + "' is not an IPv4 address");
  return a;
}

}  // namespace

Connection::~Connection() { close(); }

Connection::Connection(Connection&& o) noexcept : fd_(o.fd_), peer_(std::move(o.peer_)) { o.fd_ = -1; }

Connection& Connection::operator=(Connection&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    peer_ = std::move(o.peer_);
    o.fd_ = -1;
  }
  return *this;
}

Connection Connection::connect(const std::string& host, int port, double timeout_s) {
  const sockaddr_in a = address(host, port);
  const std::string peer = host + ":" + std::to_string(port);
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw SocketError(peer + ": socket: " + errnoText());
  Connection c(fd, peer);
  const int flags = ::fcntl(fd, F_GETFL, 0);
  ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) < 0) {
    if (errno != EINPROGRESS) throw SocketError(peer + ": connect: " + errnoText());
    if (!waitFor(fd, POLLOUT, timeout_s)) throw Timeout(peer + ": no connection within " + std::to_string(timeout_s) + " s");
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err) throw SocketError(peer + ": connect: " + std::strerror(err));
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return c;
}

void Connection::send(const std::string& bytes, double timeout_s) {
  if (fd_ < 0) throw SocketError(peer_ + ": send on a closed connection");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  size_t done = 0;
  while (done < bytes.size()) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (!waitFor(fd_, POLLOUT, left)) throw Timeout(peer_ + ": send did not complete in " + std::to_string(timeout_s) + " s");
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
      throw SocketError(peer_ + ": send: " + errnoText());
    }
    done += static_cast<size_t>(n);
  }
}

std::string Connection::poll(double timeout_s, size_t max_bytes) {
  if (fd_ < 0) throw SocketError(peer_ + ": receive on a closed connection");
  if (!waitFor(fd_, POLLIN, timeout_s)) return {};
  std::string buf(max_bytes, '\0');
  for (;;) {
    const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT);
    if (n > 0) {
      buf.resize(static_cast<size_t>(n));
      return buf;
    }
    if (n == 0) throw SocketError(peer_ + ": the connection was closed by the peer");
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return {};
    throw SocketError(peer_ + ": receive: " + errnoText());
  }
}

std::string Connection::receive(double timeout_s, size_t max_bytes) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    std::string s = poll(std::max(0.0, left), max_bytes);
    if (!s.empty()) return s;
    if (left <= 0) throw Timeout(peer_ + ": nothing received in " + std::to_string(timeout_s) + " s");
  }
}

void Connection::close() {
  if (fd_ >= 0) {
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
    fd_ = -1;
  }
}

Listener::Listener(int port) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw SocketError("listen: socket: " + errnoText());
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (port < 0 || port > 65535) throw SocketError("listen: port " + std::to_string(port) + " is out of 0..65535");
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) < 0 || ::listen(fd_, 64) < 0) {
    const std::string e = errnoText();
    close();
    throw SocketError("listen on 127.0.0.1:" + std::to_string(port) + ": " + e);
  }
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

Listener::~Listener() { close(); }

Listener::Listener(Listener&& o) noexcept : fd_(o.fd_), port_(o.port_) { o.fd_ = -1; }

Listener& Listener::operator=(Listener&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    port_ = o.port_;
    o.fd_ = -1;
  }
  return *this;
}

Connection Listener::accept(double timeout_s) {
  if (fd_ < 0) throw SocketError("accept on a closed listener");
  if (!waitFor(fd_, POLLIN, timeout_s)) return {};
  sockaddr_in a{};
  socklen_t len = sizeof a;
  const int fd = ::accept4(fd_, reinterpret_cast<sockaddr*>(&a), &len, SOCK_CLOEXEC);
  if (fd < 0) {
    if (errno == EAGAIN || errno == EINTR || errno == ECONNABORTED) return {};
    throw SocketError("accept: " + errnoText());
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  char ip[INET_ADDRSTRLEN] = {0};
  ::inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
  return Connection(fd, std::string(ip) + ":" + std::to_string(ntohs(a.sin_port)));
}

void Listener::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

}  // namespace robot::tcp
