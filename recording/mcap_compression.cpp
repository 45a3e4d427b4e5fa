#include "mcap_compression.h"

#include <lz4frame.h>
#include <zstd.h>

#include <cstring>

namespace foresight::mcap {

Compression parse_compression(const std::string& name) {
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  if (name == "none" || name.empty()) return Compression::kNone;
  throw Error("compression '" + name + "' is not one of zstd, lz4, none");
}

const char* compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

namespace detail {

void compress(Compression c, int zstd_level, const std::vector<uint8_t>& in, std::vector<uint8_t>& scratch,
              const uint8_t*& records, size_t& records_size, const std::string& file) {
  records = in.data();
  records_size = in.size();
  switch (c) {
    case Compression::kNone:
      break;
    case Compression::kZstd: {
      scratch.resize(ZSTD_compressBound(in.size()));
      const size_t r = ZSTD_compress(scratch.data(), scratch.size(), in.data(), in.size(), zstd_level);
      if (ZSTD_isError(r)) throw Error(file + ": zstd: " + ZSTD_getErrorName(r));
      records = scratch.data();
      records_size = r;
      break;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t prefs;
      std::memset(&prefs, 0, sizeof prefs);
      prefs.frameInfo.contentSize = in.size();
      scratch.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const size_t r = LZ4F_compressFrame(scratch.data(), scratch.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(r)) throw Error(file + ": lz4: " + LZ4F_getErrorName(r));
      records = scratch.data();
      records_size = r;
      break;
    }
  }
}

bool decompress(const std::string& compression, const uint8_t* src, size_t n, uint64_t uncompressed_size,
                std::vector<uint8_t>& out, std::string& why) {
  // A damaged header can announce any size; no chunk of this library comes near 1 GiB.
  constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 30;
  if (uncompressed_size > kMaxChunkBytes) {
    why = "implausible uncompressed size " + std::to_string(uncompressed_size);
    return false;
  }
  out.resize(uncompressed_size);
  if (compression.empty()) {
    if (n != uncompressed_size) {
      why = "uncompressed chunk size mismatch";
      return false;
    }
    if (n) std::memcpy(out.data(), src, n);
    return true;
  }
  if (compression == "zstd") {
    const size_t r = ZSTD_decompress(out.data(), out.size(), src, n);
    if (ZSTD_isError(r) || r != uncompressed_size) {
      why = std::string("zstd: ") + (ZSTD_isError(r) ? ZSTD_getErrorName(r) : "size mismatch");
      return false;
    }
    return true;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      why = "lz4: no context";
      return false;
    }
    size_t in_pos = 0, out_pos = 0;
    bool good = true;
    while (in_pos < n) {
      size_t src_size = n - in_pos, dst_size = out.size() - out_pos;
      const size_t r = LZ4F_decompress(ctx, out.data() + out_pos, &dst_size, src + in_pos, &src_size, nullptr);
      if (LZ4F_isError(r)) {
        why = std::string("lz4: ") + LZ4F_getErrorName(r);
        good = false;
        break;
      }
      in_pos += src_size;
      out_pos += dst_size;
      if (r == 0) break;
      if (src_size == 0 && dst_size == 0) {
        why = "lz4: no progress";
        good = false;
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (good && out_pos != uncompressed_size) {
      why = "lz4: size mismatch";
      good = false;
    }
    return good;
  }
  why = "unknown compression '" + compression + "'";
  return false;
}

}  // namespace detail

}  // namespace foresight::mcap
