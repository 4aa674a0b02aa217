// Stability of half-angle slicing where it is known to pop: as the angle between view
// and light passes 90 degrees the slice normal jumps by 90 degrees (from the half
// vector of view and light to that of -view and light) and the compositing order flips.
// The image change between neighbouring angles at the switch must stay within k = 2
// times the median change between neighbouring angles elsewhere. k = 2 leaves room for
// the measured 1.3x (1.32e-3 against a median 1.0e-3, 48x48, spacing 1 voxel) while a
// visible pop — an image change of the size of the method's error, ~1e-2 here without
// the light midpoint correction — would exceed it many times over.
#include <catch2/catch.hpp>

#include <algorithm>

#include "tests/test_scenes.h"

using namespace dtvr;
using namespace dtvr::testing;

TEST_CASE("the switch between back-to-front and front-to-back at 90 degrees does not pop",
          "[device][stability]") {
  Volume volume = make_procedural("blobs", {24, 24, 24});
  volume.min_max(volume.range_lo, volume.range_hi);
  const glm::dvec3 view(0.3, 1.0, -0.2);
  std::vector<Image> images;
  for (int deg = 80; deg <= 100; ++deg) {
    Scene s = make_scene(volume, view, at_angle(view, glm::dvec3(0.2, 0, 1), deg), 48, 48);
    s.quality.slice_spacing = 1.0;
    s.quality.light_resolution = 96;
    RenderOptions o;
    images.push_back(render(s, volume, o).image);
  }
  std::vector<double> elsewhere, at_switch;
  for (size_t i = 1; i < images.size(); ++i) {
    const int deg = 80 + int(i);  // change from deg - 1 to deg
    const double change = image_difference(images[i], images[i - 1]).rms;
    (deg == 90 || deg == 91 ? at_switch : elsewhere).push_back(change);
  }
  std::sort(elsewhere.begin(), elsewhere.end());
  const double median = elsewhere[elsewhere.size() / 2];
  WARN("image change per degree: median " << median << ", at the switch " << at_switch[0] << " and "
                                          << at_switch[1]);
  for (double c : at_switch) CHECK(c <= 2.0 * median);
  // The light turns a degree a frame, so the shading changes every frame: an image that
  // never changed (a light ignored, a stale frame) would pass the bound above with 0.
  // Measured median 1.0e-3; a fifth of it is still far above float rounding.
  CHECK(median >= 2e-4);
  CHECK(elsewhere.front() > 0.0);
}
