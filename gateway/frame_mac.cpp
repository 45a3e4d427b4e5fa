#include "frame_mac.h"

// The SHA-256 context as a plain struct (copied per tag, without allocation) is OpenSSL's low-level
// interface, which 3.0 marks deprecated in favour of EVP (whose context copies allocate).
#define OPENSSL_SUPPRESS_DEPRECATED
#include <openssl/crypto.h>
#include <openssl/sha.h>

#include <cstring>

namespace foresight::gateway {

// SHA-256 with (key ^ ipad) and (key ^ opad) absorbed: HMAC(K, m) = H(K^opad || H(K^ipad || m)).
struct FrameMac::Pads {
  SHA256_CTX inner, outer;
};

FrameMac::FrameMac(const std::vector<uint8_t>& key) : pads_(std::make_unique<Pads>()) {
  uint8_t k[SHA256_CBLOCK] = {};  // the key, zero-padded to the block (64 bytes), hashed if longer
  if (key.size() > SHA256_CBLOCK) {
    SHA256(key.data(), key.size(), k);
  } else if (!key.empty()) {
    std::memcpy(k, key.data(), key.size());
  }
  uint8_t ipad[SHA256_CBLOCK], opad[SHA256_CBLOCK];
  for (size_t i = 0; i < SHA256_CBLOCK; ++i) {
    ipad[i] = static_cast<uint8_t>(k[i] ^ 0x36);
    opad[i] = static_cast<uint8_t>(k[i] ^ 0x5c);
  }
  SHA256_Init(&pads_->inner);
  SHA256_Update(&pads_->inner, ipad, sizeof ipad);
  SHA256_Init(&pads_->outer);
  SHA256_Update(&pads_->outer, opad, sizeof opad);
  OPENSSL_cleanse(k, sizeof k);
  OPENSSL_cleanse(ipad, sizeof ipad);
  OPENSSL_cleanse(opad, sizeof opad);
}

FrameMac::~FrameMac() {
  if (pads_) OPENSSL_cleanse(pads_.get(), sizeof *pads_);
}

void FrameMac::tag(const uint8_t* p, size_t n, uint8_t out[kMacTagSize]) const {
  SHA256_CTX c = pads_->inner;
  uint8_t inner[SHA256_DIGEST_LENGTH];
  SHA256_Update(&c, p, n);
  SHA256_Final(inner, &c);
  c = pads_->outer;
  SHA256_Update(&c, inner, sizeof inner);
  SHA256_Final(out, &c);
}

bool FrameMac::verify(const uint8_t* p, size_t n, const uint8_t tag_in[kMacTagSize]) const {
  uint8_t t[kMacTagSize];
  tag(p, n, t);
  return CRYPTO_memcmp(t, tag_in, kMacTagSize) == 0;
}

}  // namespace foresight::gateway
