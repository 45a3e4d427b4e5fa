// A UDP socket on 127.0.0.1 (RAII; copy and move deleted): the gateway's and the emulator's link.
#pragma once

#include <cstddef>
#include <cstdint>
#include <netinet/in.h>
#include <string>

namespace foresight::gateway {

// One bound UDP socket; every call's failure throws std::runtime_error naming the call and errno.
class UdpSocket {
 public:
  // recv's results other than a size.
  static constexpr long kNone = -1;     // no datagram came in the time
  static constexpr long kForeign = -2;  // one came from an address other than the peer (only_from_peer): dropped

  // Binds 127.0.0.1:port (0: an ephemeral port).
  explicit UdpSocket(uint16_t port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  uint16_t port() const { return port_; }
  // Sends n bytes to the peer (set_peer or the last sender).
  void send(const uint8_t* p, size_t n);
  // Waits up to timeout_ns (0: does not wait) for a datagram; its size, kNone if none came, or
  // kForeign if it came from another address than the peer while only_from_peer. The sender of a
  // datagram taken becomes the peer when remember_sender (and not only_from_peer).
  long recv(uint8_t* p, size_t cap, int64_t timeout_ns, bool remember_sender);
  // The peer, "host:port" (IPv4).
  void set_peer(const std::string& host_port);
  // The sender of the last datagram recv returned becomes the peer.
  void adopt_last_sender();
  bool has_peer() const { return has_peer_; }
  // Datagrams from any address but the peer's are dropped by recv (kForeign).
  void set_only_from_peer(bool on) { only_from_peer_ = on; }
  bool only_from_peer() const { return only_from_peer_; }
  // "host:port" of the last sender recv saw (taken or dropped), for messages.
  std::string last_sender() const;

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
  sockaddr_in peer_{};
  sockaddr_in last_from_{};
  bool has_peer_ = false;
  bool only_from_peer_ = false;
};

}  // namespace foresight::gateway
