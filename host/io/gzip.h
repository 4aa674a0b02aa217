// gzip (and zlib) decoding of volume data with the exact size the header promises: whole
// into memory (inflate_exactly), or streamed a chunk at a time (InflateReader), so that a
// rank can keep only the voxels of its own bricks (host/io/gzip_file_source.h).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace dtvr {

// Deflate's densest code, a 258-byte match in 2 bits, expands at most 1032:1 (zlib's
// FAQ, "maximum compression ratio"), so n compressed bytes never hold more than 1032 n:
// a header that promises more is refused before the output is allocated.
constexpr uint64_t kMaxDeflateRatio = 1032;
// The refusal above, as the one-line error naming `path`.
void check_deflate_ratio(const std::string& path, uint64_t compressed, uint64_t expected);

// Inflates a gzip or zlib stream (windowBits 15+32 detects which) into exactly `expected`
// bytes. Concatenated gzip members, as written by pigz and friends, are followed. More or
// fewer bytes, corrupt data or a missing trailer are a dtvr::Error naming `path`.
std::vector<uint8_t> inflate_exactly(const std::string& path, const std::vector<uint8_t>& in,
                                     uint64_t expected);

// A gzip or zlib stream decoded on demand, front to back, with inflate_exactly's rules.
// `feed` hands out the next piece of compressed input (setting `data`; 0 at the end).
class InflateReader {
 public:
  using Feed = std::function<size_t(const uint8_t*& data)>;
  InflateReader(std::string path, Feed feed);
  ~InflateReader();
  InflateReader(const InflateReader&) = delete;
  InflateReader& operator=(const InflateReader&) = delete;

  // Decodes the next `count` bytes into `out`; the stream ending before them is a
  // dtvr::Error ("expected `expected` bytes of decompressed data, found ...").
  void read(uint8_t* out, uint64_t count, uint64_t expected);
  // After `expected` bytes: the stream must end there, with its trailer.
  void check_end(uint64_t expected);
  uint64_t produced() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// A Feed reading the file `path` from byte `offset` to its end, a chunk at a time.
InflateReader::Feed file_feed(const std::string& path, uint64_t offset);

}  // namespace dtvr
