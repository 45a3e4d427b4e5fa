#include "udp.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <poll.h>
#include <ctime>
#include <stdexcept>
#include <sys/socket.h>
#include <unistd.h>

namespace foresight::gateway {

namespace {
[[noreturn]] void fail(const char* call) { throw std::runtime_error(std::string(call) + ": " + std::strerror(errno)); }
}  // namespace

UdpSocket::UdpSocket(uint16_t port) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
    const int e = errno;
    ::close(fd_);
    if (e == EADDRINUSE)
      throw std::runtime_error("bind 127.0.0.1:" + std::to_string(port) + ": address already in use: another process "
                               "holds this UDP port (free it, or choose another port in the configuration)");
    errno = e;
    fail(("bind 127.0.0.1:" + std::to_string(port)).c_str());
  }
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) < 0) fail("getsockname");
  port_ = ntohs(a.sin_port);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::set_peer(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos) throw std::invalid_argument("address '" + host_port + "' is not host:port");
  peer_ = {};
  peer_.sin_family = AF_INET;
  peer_.sin_port = htons(static_cast<uint16_t>(std::stoul(host_port.substr(colon + 1))));
  if (::inet_pton(AF_INET, host_port.substr(0, colon).c_str(), &peer_.sin_addr) != 1)
    throw std::invalid_argument("address '" + host_port + "': not an IPv4 address");
  has_peer_ = true;
}

void UdpSocket::adopt_last_sender() {
  peer_ = last_from_;
  has_peer_ = true;
}

std::string UdpSocket::last_sender() const {
  char host[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &last_from_.sin_addr, host, sizeof host);
  return std::string(host) + ":" + std::to_string(ntohs(last_from_.sin_port));
}

void UdpSocket::send(const uint8_t* p, size_t n) {
  if (!has_peer_) return;
  // A full buffer or an absent peer loses the frame, as a wire would; the receiver counts it.
  if (::sendto(fd_, p, n, 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_) < 0 && errno != EAGAIN &&
      errno != ECONNREFUSED && errno != ENOBUFS)
    fail("sendto");
}

long UdpSocket::recv(uint8_t* p, size_t cap, int64_t timeout_ns, bool remember_sender) {
  pollfd pf{fd_, POLLIN, 0};
  const int64_t t = timeout_ns < 0 ? 0 : timeout_ns;
  const timespec ts{static_cast<time_t>(t / 1000000000), static_cast<long>(t % 1000000000)};
  for (;;) {
    const int r = ::ppoll(&pf, 1, &ts, nullptr);
    if (r < 0) {
      if (errno == EINTR) return kNone;
      fail("poll");
    }
    if (r == 0) return kNone;
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, p, cap, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EAGAIN || errno == ECONNREFUSED || errno == EINTR) return kNone;
      fail("recvfrom");
    }
    last_from_ = from;
    if (only_from_peer_ &&
        (!has_peer_ || from.sin_addr.s_addr != peer_.sin_addr.s_addr || from.sin_port != peer_.sin_port))
      return kForeign;
    if (remember_sender && !only_from_peer_) {
      peer_ = from;
      has_peer_ = true;
    }
    return static_cast<long>(n);
  }
}

}  // namespace foresight::gateway
