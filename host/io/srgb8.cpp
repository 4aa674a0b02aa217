// The exact table behind srgb8: the formula is a step function of the linear value, so
// it is enough to know where each step begins. Values in [2^-14, 1) fall into buckets
// of 2^-10 of an octave (the top ten mantissa bits); a bucket is so narrow that it
// holds at most one step's beginning (the curve rises at most 4.3e-4 across one, less
// than the 1/255 of a step), which is found once by bisecting the bucket's doubles with
// the formula itself. A code is then its bucket's first code, plus one from that edge
// on. Below 2^-14 the formula gives 0 (12.92 * 2^-14 * 255 = 0.2), from 1 on 255.
#include "host/io/srgb8.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

namespace dtvr {

uint8_t srgb8_by_formula(double linear) {
  if (!(linear > 0.0)) return 0;  // also maps NaN to 0
  const double v =
      linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
  return uint8_t(std::lround(std::min(v, 1.0) * 255.0));
}

namespace {

constexpr int kMantissaBits = 52, kBucketBits = 10, kOctaves = 14;
constexpr uint64_t kExponentBias = 1023;
// The bits of 2^-14, the first bucket's first value.
constexpr uint64_t kFirstBits = (kExponentBias - kOctaves) << kMantissaBits;
constexpr int kBucketShift = kMantissaBits - kBucketBits;
constexpr size_t kBuckets = size_t(kOctaves) << kBucketBits;

// Positive doubles order as their bit patterns do, so buckets and bisection work on
// the bits.
uint64_t bits_of(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}

double double_of(uint64_t bits) {
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

class Srgb8Table {
 public:
  Srgb8Table() : first_(kBuckets), edge_(kBuckets) {
    for (size_t b = 0; b < kBuckets; ++b) fill(b);
  }

  uint8_t operator()(double linear) const {
    if (!(linear >= double_of(kFirstBits))) return 0;  // also NaN
    if (linear >= 1.0) return 255;
    const size_t b = size_t((bits_of(linear) - kFirstBits) >> kBucketShift);
    return uint8_t(first_[b] + (linear >= edge_[b] ? 1 : 0));
  }

 private:
  void fill(size_t b) {
    const uint64_t low = kFirstBits + (uint64_t(b) << kBucketShift);
    const uint64_t high = low + (uint64_t(1) << kBucketShift) - 1;  // the last double
    first_[b] = srgb8_by_formula(double_of(low));
    const int last = srgb8_by_formula(double_of(high));
    if (last == first_[b]) {
      edge_[b] = std::numeric_limits<double>::infinity();
      return;
    }
    if (last != first_[b] + 1) throw std::logic_error("srgb8: a bucket spans two steps");
    edge_[b] = double_of(first_step(low, high, first_[b]));
  }

  // The smallest bits in (low, high] whose code exceeds `code` (that of low).
  static uint64_t first_step(uint64_t low, uint64_t high, int code) {
    while (high - low > 1) {
      const uint64_t middle = low + (high - low) / 2;
      (srgb8_by_formula(double_of(middle)) > code ? high : low) = middle;
    }
    return high;
  }

  std::vector<uint8_t> first_;  // the code of the bucket's first value
  std::vector<double> edge_;    // where the code steps up by one, or infinity
};

}  // namespace

uint8_t srgb8(double linear) {
  static const Srgb8Table table;  // built once, thread-safely, in about a millisecond
  return table(linear);
}

}  // namespace dtvr
