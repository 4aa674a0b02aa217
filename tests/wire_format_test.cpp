// The wire formats of shadow maps and framelet pieces (comm/wire_format.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "host/core/error.h"
#include "comm/wire_format.h"

using namespace dtvr;

namespace {

// `count` RGBA pixels, a fraction `fill` of them non-empty, in runs of random length.
std::vector<float> sparse_pixels(size_t count, double fill, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> v(count * 4, 0.0f);
  size_t i = 0;
  bool on = false;
  while (i < count) {
    const size_t run = 1 + rng() % 40;
    const bool want = std::uniform_real_distribution<double>(0, 1)(rng) < fill;
    on = want;
    for (size_t k = 0; k < run && i < count; ++k, ++i)
      if (on)
        for (int c = 0; c < 4; ++c) v[i * 4 + c] = value(rng);
  }
  return v;
}

std::vector<float> round_trip(const std::vector<float>& v, int channels, float empty, WireFormat f,
                              size_t* bytes = nullptr) {
  const size_t count = v.size() / channels;
  const std::vector<uint8_t> m = encode_values(v.data(), count, channels, empty, f);
  if (bytes) *bytes = m.size();
  std::vector<float> out(v.size(), -7.0f);
  decode_values(m.data(), m.size(), out.data(), count, channels, empty, f, "test");
  return out;
}

}  // namespace

TEST_CASE("wire: dense and sparse are lossless, and sparse sends only non-empty pixels", "[wire]") {
  for (double fill : {0.0, 0.05, 0.3, 0.7, 1.0}) {
    INFO("fill " << fill);
    const std::vector<float> v = sparse_pixels(5000, fill, 17);
    size_t dense_bytes = 0, sparse_bytes = 0;
    CHECK(round_trip(v, 4, 0.0f, WireFormat::Dense, &dense_bytes) == v);
    CHECK(round_trip(v, 4, 0.0f, WireFormat::Sparse, &sparse_bytes) == v);
    CHECK(dense_bytes == v.size() * 4);  // exactly the floats: partition.h's counts hold
    size_t active = 0;
    for (size_t i = 0; i < 5000; ++i) active += v[i * 4] != 0 || v[i * 4 + 1] != 0 || v[i * 4 + 2] != 0 || v[i * 4 + 3] != 0;
    // Never more than the header above dense, and for sparse content close to the
    // active pixels' bytes (the runs cost 8 bytes each, one per <= 40 pixels here).
    CHECK(sparse_bytes <= dense_bytes + 16);
    if (fill <= 0.3) CHECK(sparse_bytes < 16 + active * 16 * 1.3 + 64);
  }
  // An empty piece is a header and nothing else.
  const std::vector<float> zeros(4 * 1000, 0.0f);
  size_t bytes = 0;
  CHECK(round_trip(zeros, 4, 0.0f, WireFormat::Sparse, &bytes) == zeros);
  CHECK(bytes == 16 + 8);
}

TEST_CASE("wire: shadow maps are empty where the transmittance is 1", "[wire]") {
  std::vector<float> t(300 * 200, 1.0f);
  for (int j = 50; j < 90; ++j)
    for (int i = 100; i < 180; ++i) t[j * 300 + i] = 0.25f + 0.001f * float(i - j);
  size_t bytes = 0;
  CHECK(round_trip(t, 1, 1.0f, WireFormat::Sparse, &bytes) == t);
  CHECK(bytes == 16 + 41 * 8 + 40 * 80 * 4);  // 40 rows: a run each, plus the trailing skip
}

TEST_CASE("wire: sparse16 stores halves within their rounding error", "[wire]") {
  const std::vector<float> v = sparse_pixels(3000, 0.5, 5);
  size_t bytes16 = 0, bytes32 = 0;
  const std::vector<float> back = round_trip(v, 4, 0.0f, WireFormat::Sparse16, &bytes16);
  round_trip(v, 4, 0.0f, WireFormat::Sparse, &bytes32);
  double worst = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] == 0.0f) REQUIRE(back[i] == 0.0f);  // empty stays exactly empty
    // IEEE half: 11 significant bits, so rounding is within 2^-11 relative (normal
    // range; values here are >= 2^-14 or 0 except for rare tiny draws).
    if (std::fabs(v[i]) > 6.2e-5f) worst = std::max(worst, std::fabs(double(back[i]) - v[i]) / std::fabs(v[i]));
  }
  CHECK(worst <= std::ldexp(1.0, -11));
  CHECK(worst > 0);  // it really is lossy: the test would notice float32 passing as half
  CHECK(bytes16 < 0.6 * bytes32);
}

TEST_CASE("wire: malformed messages are errors, not garbage", "[wire]") {
  const std::vector<float> v = sparse_pixels(100, 0.5, 3);
  std::vector<uint8_t> m = encode_values(v.data(), 100, 4, 0.0f, WireFormat::Sparse);
  std::vector<float> out(400);
  auto decode = [&](const std::vector<uint8_t>& msg, size_t count, WireFormat f) {
    decode_values(msg.data(), msg.size(), out.data(), count, 4, 0.0f, f, "piece");
  };
  CHECK_NOTHROW(decode(m, 100, WireFormat::Sparse));
  CHECK_THROWS_AS(decode(m, 99, WireFormat::Sparse), Error);  // count disagrees
  std::vector<uint8_t> cut(m.begin(), m.end() - 4);
  CHECK_THROWS_AS(decode(cut, 100, WireFormat::Sparse), Error);  // truncated
  CHECK_THROWS_AS(decode(std::vector<uint8_t>(8), 100, WireFormat::Sparse), Error);  // no header
  CHECK_THROWS_AS(decode(m, 100, WireFormat::Dense), Error);  // formats disagree
  // A run that claims more pixels than the piece has.
  std::vector<uint8_t> overrun = m;
  uint32_t huge = 1000;
  std::memcpy(overrun.data() + 16, &huge, 4);
  CHECK_THROWS_AS(decode(overrun, 100, WireFormat::Sparse), Error);
  CHECK(parse_wire_format("sparse16") == WireFormat::Sparse16);
  CHECK_THROWS_AS(parse_wire_format("rle"), Error);
}
