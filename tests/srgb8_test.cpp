// srgb8's table must give the formula's codes bit for bit (dtvr's .png files must not
// change): checked beside every step of the curve, where a table would go wrong, at
// the ends, and at many values in between.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "host/io/srgb8.h"

namespace {

// Where the formula's code should step from k - 1 to k: the curve's inverse at
// (k - 0.5) / 255, good to a few ulps.
double step_estimate(int k) {
  const double v = (k - 0.5) / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

int mismatches_near(double centre, int ulps) {
  int bad = 0;
  double v = centre;
  for (int i = 0; i < ulps; ++i) v = std::nextafter(v, 0.0);
  for (int i = 0; i < 2 * ulps; ++i, v = std::nextafter(v, 2.0))
    bad += dtvr::srgb8(v) != dtvr::srgb8_by_formula(v);
  return bad;
}

}  // namespace

TEST_CASE("srgb8 gives the formula's code beside every step", "[encode][srgb8]") {
  for (int k = 1; k <= 255; ++k) {
    INFO("step to " << k);
    CHECK(mismatches_near(step_estimate(k), 2000) == 0);
    // The steps are where they belong: halfway to the next one the code is k.
    const double next = k < 255 ? step_estimate(k + 1) : 1.0;
    CHECK(int(dtvr::srgb8(0.5 * (step_estimate(k) + next))) == k);
  }
}

TEST_CASE("srgb8 gives the formula's code at the ends and in between", "[encode][srgb8]") {
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {std::nan(""), -inf, -1.0, -0.0, 0.0, 1e-310, std::ldexp(1.0, -14),
                   std::nextafter(std::ldexp(1.0, -14), 0.0), 0.0031308,
                   std::nextafter(1.0, 0.0), 1.0, 1.5, inf}) {
    INFO("value " << v);
    CHECK(int(dtvr::srgb8(v)) == int(dtvr::srgb8_by_formula(v)));
  }
  CHECK(dtvr::srgb8(1.0) == 255);
  CHECK(dtvr::srgb8(0.5) == 188);

  std::mt19937_64 random(12);
  std::uniform_real_distribution<double> linear(-0.1, 1.1), exponent(-20.0, 0.0);
  int bad = 0;
  for (int i = 0; i < 200000; ++i) {
    const double a = linear(random), b = std::exp2(exponent(random));
    bad += (dtvr::srgb8(a) != dtvr::srgb8_by_formula(a)) + (dtvr::srgb8(b) != dtvr::srgb8_by_formula(b));
  }
  CHECK(bad == 0);
}
