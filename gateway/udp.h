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
  // Binds 127.0.0.1:port (0: an ephemeral port).
  explicit UdpSocket(uint16_t port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  uint16_t port() const { return port_; }
  // Sends n bytes to the peer (set_peer or the last sender).
  void send(const uint8_t* p, size_t n);
  // Waits up to timeout_ns (0: does not wait) for a datagram; its size, or -1 if none came.
  // The sender becomes the peer when remember_sender.
  long recv(uint8_t* p, size_t cap, int64_t timeout_ns, bool remember_sender);
  // The peer, "host:port".
  void set_peer(const std::string& host_port);
  bool has_peer() const { return has_peer_; }

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
  sockaddr_in peer_{};
  bool has_peer_ = false;
};

}  // namespace foresight::gateway
