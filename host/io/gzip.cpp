#include "host/io/gzip.h"

#include <zlib.h>

#include <algorithm>
#include <fstream>

#include "host/io/file_bytes.h"

namespace dtvr {

namespace {
// zlib counts bytes in 32-bit uInt, so large buffers go through it in chunks.
constexpr size_t kZlibChunk = size_t(1) << 30;
// Compressed bytes read from a file at a time.
constexpr size_t kFileChunk = size_t(1) << 20;
}  // namespace

// One inflate stream: zlib's state and the compressed input it has been handed.
struct InflateReader::State {
  std::string path;
  Feed feed;
  z_stream zs{};
  bool initialised = false;
  bool input_done = false;  // feed said there is no more
  bool ended = false;       // a member's end was seen just now: its trailer checked out
  bool finished = false;    // no more output can come
  uint64_t produced = 0;

  // Makes sure zlib has input, if any is left; false when none is.
  bool input_left() {
    if (zs.avail_in > 0) return true;
    if (input_done) return false;
    const uint8_t* data = nullptr;
    const size_t n = feed(data);
    if (n == 0) {
      input_done = true;
      return false;
    }
    zs.next_in = const_cast<Bytef*>(data);
    zs.avail_in = uInt(n);
    return true;
  }

  // At a member's end: concatenated members go on, unless no input is left.
  void next_member() {
    ended = false;
    if (inflateReset(&zs) != Z_OK) fail_file(path, "cannot reset zlib");
  }

  // One inflate() call into [out, out + room); returns the bytes it made.
  uInt step(uint8_t* out, uInt room) {
    if (ended) next_member();
    const bool have_input = input_left();
    zs.next_out = out;
    zs.avail_out = room;
    const int ret = inflate(&zs, Z_NO_FLUSH);
    const uInt made = room - zs.avail_out;
    produced += made;
    if (ret == Z_STREAM_END) {
      ended = true;
      finished = !input_left();
    } else if (ret == Z_BUF_ERROR && !have_input) {
      finished = true;  // cut short: the caller counts
    } else if (ret != Z_OK) {
      fail_file(path, std::string("corrupt gzip data (") + (zs.msg ? zs.msg : "zlib error") + ")");
    }
    return made;
  }
};

InflateReader::InflateReader(std::string path, Feed feed) : s_(std::make_unique<State>()) {
  s_->path = std::move(path);
  s_->feed = std::move(feed);
  if (inflateInit2(&s_->zs, 15 + 32) != Z_OK) fail_file(s_->path, "cannot initialise zlib");
  s_->initialised = true;
}

InflateReader::~InflateReader() {
  if (s_->initialised) inflateEnd(&s_->zs);
}

uint64_t InflateReader::produced() const { return s_->produced; }

void InflateReader::read(uint8_t* out, uint64_t count, uint64_t expected) {
  while (count > 0 && !s_->finished) {
    const uInt made = s_->step(out, uInt(std::min<uint64_t>(count, kZlibChunk)));
    out += made;
    count -= made;
  }
  if (count > 0) fail_file(s_->path, byte_count_mismatch(expected, s_->produced, "decompressed data"));
}

void InflateReader::check_end(uint64_t expected) {
  // A member that ended exactly at the last byte ends the data (what follows is ignored,
  // as before); otherwise the stream must end with nothing more in it.
  uint8_t overflow = 0;
  while (!s_->ended && !s_->finished)
    if (s_->step(&overflow, 1) > 0)
      fail_file(s_->path, "gzip data hold more than the " + std::to_string(expected) + " bytes expected");
  if (!s_->ended) fail_file(s_->path, "gzip data end before their trailer (truncated?)");
}

void check_deflate_ratio(const std::string& path, uint64_t compressed, uint64_t expected) {
  if (expected / kMaxDeflateRatio > compressed)
    fail_file(path, "gzip data of " + std::to_string(compressed) + " bytes cannot hold the " +
                        std::to_string(expected) + " bytes expected (deflate expands at most 1032:1)");
}

std::vector<uint8_t> inflate_exactly(const std::string& path, const std::vector<uint8_t>& in,
                                     uint64_t expected) {
  check_deflate_ratio(path, in.size(), expected);
  size_t fed = 0;
  InflateReader reader(path, [&](const uint8_t*& data) {
    const size_t n = std::min(in.size() - fed, kZlibChunk);
    data = in.data() + fed;
    fed += n;
    return n;
  });
  std::vector<uint8_t> out(expected);
  reader.read(out.data(), expected, expected);
  reader.check_end(expected);
  return out;
}

InflateReader::Feed file_feed(const std::string& path, uint64_t offset) {
  auto in = std::make_shared<std::ifstream>(path, std::ios::binary);
  if (!*in) fail_file(path, "cannot open for reading");
  in->seekg(std::streamoff(offset));
  auto buffer = std::make_shared<std::vector<uint8_t>>(kFileChunk);
  return [in, buffer, path](const uint8_t*& data) -> size_t {
    in->read(reinterpret_cast<char*>(buffer->data()), std::streamsize(buffer->size()));
    if (in->bad()) fail_file(path, "read failed");
    data = buffer->data();
    return size_t(in->gcount());
  };
}

}  // namespace dtvr
