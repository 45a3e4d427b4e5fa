// HMAC-SHA256 (RFC 2104 over FIPS 180-4 SHA-256, OpenSSL's libcrypto) of the gateway's frames with a
// shared secret key (gateway/PROTOCOL.md, "Authentication"). The key's inner and outer pads are
// hashed once, at construction: a tag costs two SHA-256 finishes and allocates nothing. Pure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace foresight::gateway {

inline constexpr size_t kMacTagSize = 32;  // bytes of an HMAC-SHA256 tag

// One key's HMAC-SHA256. Copy and move are deleted (it holds the key's hashed pads).
class FrameMac {
 public:
  // The key, any length (RFC 2104: longer than 64 bytes is hashed first); at least 32 bytes is what
  // the configuration's checks ask for (gateway_config.h load_mac_key).
  explicit FrameMac(const std::vector<uint8_t>& key);
  ~FrameMac();
  FrameMac(const FrameMac&) = delete;
  FrameMac& operator=(const FrameMac&) = delete;
  // The tag of n bytes into out.
  void tag(const uint8_t* p, size_t n, uint8_t out[kMacTagSize]) const;
  // Whether `tag` is the tag of the n bytes (compared in constant time).
  bool verify(const uint8_t* p, size_t n, const uint8_t tag[kMacTagSize]) const;

 private:
  struct Pads;
  std::unique_ptr<Pads> pads_;
};

}  // namespace foresight::gateway
