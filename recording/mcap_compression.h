// Chunk compression for the MCAP library: zstd, lz4 frame or none. Internal to recording/mcap_*.cpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mcap.h"

namespace foresight::mcap::detail {

// Compresses in with c (zstd at zstd_level) into scratch; sets records/records_size to the bytes to
// store (in itself for kNone). Throws Error naming `file` if the compressor fails.
void compress(Compression c, int zstd_level, const std::vector<uint8_t>& in, std::vector<uint8_t>& scratch,
              const uint8_t*& records, size_t& records_size, const std::string& file);

// Decompresses a chunk's n stored bytes into out (uncompressed_size bytes); false, with why, if the
// compression is unknown or the bytes do not decompress to exactly that size.
bool decompress(const std::string& compression, const uint8_t* src, size_t n, uint64_t uncompressed_size,
                std::vector<uint8_t>& out, std::string& why);

}  // namespace foresight::mcap::detail
