// A real gzip stream (windowBits 15+16, not zlib's default wrapper) of some bytes, for
// tests that write gzip-encoded volumes.
#pragma once
#include <zlib.h>

#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

namespace dtvr::testing {

inline std::vector<uint8_t> gzip(const std::vector<uint8_t>& in, int level = Z_BEST_COMPRESSION) {
  z_stream zs{};
  REQUIRE(deflateInit2(&zs, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK);
  std::vector<uint8_t> out(deflateBound(&zs, uLong(in.size())) + 32);
  zs.next_in = const_cast<Bytef*>(in.data());
  zs.avail_in = uInt(in.size());
  zs.next_out = out.data();
  zs.avail_out = uInt(out.size());
  REQUIRE(deflate(&zs, Z_FINISH) == Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

}  // namespace dtvr::testing
