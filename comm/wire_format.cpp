#include "comm/wire_format.h"

#include <algorithm>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "host/core/error.h"

namespace dtvr {

namespace {

// How the values after the header are laid out.
enum Layout : uint8_t { kDense32 = 0, kRuns32 = 1, kDense16 = 2, kRuns16 = 3 };

struct Header {
  uint32_t count;
  uint8_t channels;
  uint8_t layout;
  uint16_t reserved;
  uint32_t runs;  // (skip, take) pairs after the header, with a runs layout
  uint32_t active;  // values stored
};
static_assert(sizeof(Header) == 16, "wire header is 16 bytes");

// memcpy for counts that may be 0: an empty vector's data() may be null, and memcpy's
// pointers must not be, even for 0 bytes.
void copy_bytes(void* dst, const void* src, size_t n) {
  if (n > 0) std::memcpy(dst, src, n);
}

struct Run {
  uint32_t skip, take;  // `skip` empty values, then `take` stored ones
};

bool is_empty(const float* v, int channels, float empty) {
  for (int c = 0; c < channels; ++c)
    if (v[c] != empty) return false;
  return true;
}

void put_value(uint8_t*& dst, float v, bool half) {
  if (half) {
    const uint16_t h = glm::packHalf1x16(v);
    std::memcpy(dst, &h, 2);
    dst += 2;
  } else {
    std::memcpy(dst, &v, 4);
    dst += 4;
  }
}

float get_value(const uint8_t*& src, bool half) {
  if (half) {
    uint16_t h;
    std::memcpy(&h, src, 2);
    src += 2;
    return glm::unpackHalf1x16(h);
  }
  float v;
  std::memcpy(&v, src, 4);
  src += 4;
  return v;
}

}  // namespace

const char* wire_format_name(WireFormat f) {
  switch (f) {
    case WireFormat::Dense: return "dense";
    case WireFormat::Sparse: return "sparse";
    case WireFormat::Sparse16: return "sparse16";
  }
  return "?";
}

WireFormat parse_wire_format(const std::string& name) {
  for (WireFormat f : {WireFormat::Dense, WireFormat::Sparse, WireFormat::Sparse16})
    if (name == wire_format_name(f)) return f;
  throw Error("wire format \"" + name + "\": expected dense, sparse or sparse16");
}

namespace {

// The (skip, take) runs of `values`, and how many values they store.
std::vector<Run> find_runs(const float* values, size_t count, int channels, float empty, size_t& active) {
  std::vector<Run> runs;
  active = 0;
  size_t i = 0;
  while (i < count) {
    Run r{0, 0};
    while (i < count && is_empty(values + i * channels, channels, empty)) ++r.skip, ++i;
    while (i < count && !is_empty(values + i * channels, channels, empty)) ++r.take, ++i;
    runs.push_back(r);
    active += r.take;
  }
  return runs;
}

void write_dense(uint8_t* dst, const float* values, size_t count, int channels, bool half) {
  if (!half) {
    copy_bytes(dst, values, count * channels * sizeof(float));
    return;
  }
  for (size_t i = 0; i < count * channels; ++i) put_value(dst, values[i], true);
}

void write_runs(uint8_t* dst, const float* values, const std::vector<Run>& runs, int channels, bool half) {
  copy_bytes(dst, runs.data(), runs.size() * sizeof(Run));
  dst += runs.size() * sizeof(Run);
  size_t i = 0;
  for (const Run& r : runs) {
    i += r.skip;
    if (half) {
      for (size_t k = 0; k < size_t(r.take) * channels; ++k) put_value(dst, values[i * channels + k], true);
    } else {  // a run of stored values is contiguous on both sides
      copy_bytes(dst, values + i * channels, size_t(r.take) * channels * sizeof(float));
      dst += size_t(r.take) * channels * sizeof(float);
    }
    i += r.take;
  }
}

}  // namespace

std::vector<uint8_t> encode_values(const float* values, size_t count, int channels, float empty,
                                   WireFormat format) {
  if (count > UINT32_MAX || channels < 1 || channels > 255)
    throw Error("wire: cannot encode " + std::to_string(count) + " values of " + std::to_string(channels) +
                " channels");
  if (format == WireFormat::Dense) {
    std::vector<uint8_t> out(count * channels * sizeof(float));
    copy_bytes(out.data(), values, out.size());
    return out;
  }
  const bool half = format == WireFormat::Sparse16;
  const size_t value_bytes = size_t(channels) * (half ? 2 : 4);
  size_t active = 0;
  const std::vector<Run> runs = find_runs(values, count, channels, empty, active);
  const size_t dense_bytes = count * value_bytes;
  const size_t runs_bytes = runs.size() * sizeof(Run) + active * value_bytes;
  const bool use_runs = runs_bytes < dense_bytes;  // never more than the header above dense

  Header h{uint32_t(count), uint8_t(channels), 0, 0, 0, 0};
  h.layout = use_runs ? (half ? kRuns16 : kRuns32) : (half ? kDense16 : kDense32);
  h.runs = use_runs ? uint32_t(runs.size()) : 0;
  h.active = uint32_t(use_runs ? active : count);
  std::vector<uint8_t> out(sizeof h + (use_runs ? runs_bytes : dense_bytes));
  std::memcpy(out.data(), &h, sizeof h);
  if (use_runs) write_runs(out.data() + sizeof h, values, runs, channels, half);
  else write_dense(out.data() + sizeof h, values, count, channels, half);
  return out;
}

namespace {

// The header of a sparse message, checked against the piece it must fill and against
// the message's size (a message from another rank is input: nothing is trusted).
Header checked_header(const uint8_t* bytes, size_t size, size_t count, int channels, const std::string& what) {
  auto bad = [&](const std::string& why) { return Error(what + ": " + why); };
  Header h;
  if (size < sizeof h) throw bad("message of " + std::to_string(size) + " bytes is too short");
  std::memcpy(&h, bytes, sizeof h);
  if (h.count != count || h.channels != channels)
    throw bad("message holds " + std::to_string(h.count) + " values of " + std::to_string(h.channels) +
              " channels, expected " + std::to_string(count) + " of " + std::to_string(channels));
  if (h.layout > kRuns16) throw bad("unknown layout " + std::to_string(h.layout));
  const bool half = h.layout == kDense16 || h.layout == kRuns16;
  const bool runs = h.layout == kRuns32 || h.layout == kRuns16;
  const size_t value_bytes = size_t(channels) * (half ? 2 : 4);
  if (!runs && (h.runs != 0 || h.active != count)) throw bad("dense message with runs");
  if (size != sizeof h + size_t(h.runs) * sizeof(Run) + size_t(h.active) * value_bytes)
    throw bad("message has " + std::to_string(size) + " bytes, its header says otherwise");
  return h;
}

void read_runs(const Header& h, const uint8_t* src, float* out, size_t count, int channels, float empty,
               bool half, const std::string& what) {
  auto bad = [&](const std::string& why) { return Error(what + ": " + why); };
  std::vector<Run> list(h.runs);
  copy_bytes(list.data(), src, list.size() * sizeof(Run));
  src += list.size() * sizeof(Run);
  size_t i = 0, stored = 0;
  for (const Run& r : list) {
    if (uint64_t(i) + r.skip + r.take > count || stored + r.take > h.active) throw bad("runs overrun the piece");
    std::fill_n(out + i * channels, size_t(r.skip) * channels, empty);
    i += r.skip;
    if (half) {
      for (size_t k = 0; k < size_t(r.take) * channels; ++k) out[i * channels + k] = get_value(src, true);
    } else {
      copy_bytes(out + i * channels, src, size_t(r.take) * channels * sizeof(float));
      src += size_t(r.take) * channels * sizeof(float);
    }
    i += r.take;
    stored += r.take;
  }
  if (stored != h.active) throw bad("runs do not account for the stored values");
  std::fill(out + i * channels, out + count * channels, empty);
}

}  // namespace

void decode_values(const uint8_t* bytes, size_t size, float* out, size_t count, int channels,
                   float empty, WireFormat format, const std::string& what) {
  if (format == WireFormat::Dense) {
    if (size != count * channels * sizeof(float))
      throw Error(what + ": message has " + std::to_string(size) + " bytes, expected " +
                  std::to_string(count * channels * sizeof(float)));
    copy_bytes(out, bytes, size);
    return;
  }
  const Header h = checked_header(bytes, size, count, channels, what);
  const bool half = h.layout == kDense16 || h.layout == kRuns16;
  const uint8_t* src = bytes + sizeof h;
  if (h.layout == kRuns32 || h.layout == kRuns16) {
    read_runs(h, src, out, count, channels, empty, half, what);
  } else if (!half) {
    copy_bytes(out, src, count * channels * sizeof(float));
  } else {
    for (size_t i = 0; i < count * channels; ++i) out[i] = get_value(src, true);
  }
}

}  // namespace dtvr
