// The default quality against the integral (issue 15, item 3; docs/accuracy.md, "The
// default quality"): the default scene's picture free of the slice aliasing that drew a
// wood-grain cross-hatch on the phantom's skin, and CT data with opaque bone within
// 1e-3 RMS of the reference, which the paper's early-termination thresholds (0.99 / 0.01)
// missed by 2x. Measured numbers are quoted beside each bound (2-core PoCL 3.1 pthread
// device).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "host/io/volume_io.h"
#include "tests/test_scenes.h"

using namespace dtvr;

namespace {

// RMS of the grey level minus its Gaussian blur (sigma 1.5 px, separable, clamped at the
// crop's edge) over a square crop [x0, x0 + n) x [y0, y0 + n), leaving out a border of
// 4 px: the fine pattern the blur removes, without the crop's edges.
double high_pass_rms(const Image& img, int x0, int y0, int n) {
  std::vector<double> grey(size_t(n) * n), tmp(grey.size()), blurred(grey.size());
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float* p = img.pixel(x0 + x, y0 + y);
      grey[size_t(y) * n + x] = (double(p[0]) + p[1] + p[2]) / 3.0;
    }
  const int r = 5;
  std::vector<double> k(2 * r + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[size_t(i + r)] = std::exp(-0.5 * (i / 1.5) * (i / 1.5));
  auto pass = [&](const std::vector<double>& in, std::vector<double>& out, int dx, int dy) {
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        double acc = 0;
        for (int i = -r; i <= r; ++i) {
          const int xx = std::clamp(x + i * dx, 0, n - 1), yy = std::clamp(y + i * dy, 0, n - 1);
          acc += k[size_t(i + r)] * in[size_t(yy) * n + xx];
        }
        out[size_t(y) * n + x] = acc / sum;
      }
  };
  pass(grey, tmp, 1, 0);
  pass(tmp, blurred, 0, 1);
  double e = 0;
  int count = 0;
  for (int y = 4; y < n - 4; ++y)
    for (int x = 4; x < n - 4; ++x, ++count) {
      const double d = grey[size_t(y) * n + x] - blurred[size_t(y) * n + x];
      e += d * d;
    }
  return std::sqrt(e / count);
}

// A scene file of scenes/ at the default quality, `size` pixels square, against the
// reference at a quarter of 1.5 (the smallest voxel of both CT scenes here): RMS error.
double default_quality_error(const std::string& name, int size, const std::string& volume_file = "",
                             int sub_samples = 0) {
  Scene s = load_scene_file(std::string(DTVR_SOURCE_DIR) + "/scenes/" + name);
  if (!volume_file.empty()) s.volume.file = volume_file;
  if (sub_samples > 0) {  // pre-integrated, with that many sub-samples of opaque segments
    s.quality.preintegrated = true;
    s.quality.sub_samples = sub_samples;
  }
  const Volume v = load_volume(s.volume);
  resolve_scene(s, v);
  s.image.width = s.image.height = size;
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = 0.25 * 1.5;
  ro.threads = 2;
  return image_difference(render(s, v, {}).image, render_reference(s, v, ro)).rms;
}

}  // namespace

TEST_CASE("default quality: the default scene's skin shows no slice wood grain", "[device][quality]") {
  // 160x160, light 128 (the grain does not depend on the light buffer), the crop on the
  // phantom's face. Measured at light 512: post-classified at the auto spacing 5.1e-3,
  // pre-integrated (the default scene's setting) 1.9e-3, post-classified at 0.1 voxel
  // 2.25e-3 (the image's own fine detail: what is left is the 8-bit voxel grid).
  Scene s = default_scene();
  const Volume v = load_volume(s.volume);
  resolve_scene(s, v);
  s.image.width = s.image.height = 160;
  s.quality.light_resolution = 128;
  auto grain = [&](bool preintegrated, double spacing) {
    Scene t = s;
    t.quality.preintegrated = preintegrated;
    if (spacing > 0) t.quality.slice_spacing = spacing;
    return high_pass_rms(render(t, v, {}).image, 53, 53, 26);
  };
  REQUIRE(s.quality.preintegrated);
  const double fine = grain(false, 0.1), by_default = grain(true, 0), post = grain(false, 0);
  WARN("high-pass RMS on the skin: default " << by_default << ", post-classified " << post << ", 0.1 voxel "
                                             << fine);
  CHECK(by_default <= 1.2 * fine);
  CHECK(post >= 1.8 * fine);  // the measure sees the grain where it is
}

#ifdef DTVR_SHARED_DATA_DIR
TEST_CASE("default quality: headsq with its bone TF within 1e-3 of the reference", "[device][quality][data]") {
  // scenes/headsq.json (bone 0.36-1.0 nearly opaque) at 32x32 against the reference at a
  // quarter of the smallest voxel. Measured: 8.0e-4; with the paper's thresholds
  // 0.99 / 0.01, 2.15e-3.
  const double e = default_quality_error("headsq.json", 32, std::string(DTVR_SHARED_DATA_DIR) + "/headsq.nrrd");
  WARN("headsq at the default quality: RMS " << e << " against the reference");
  CHECK(e <= 1e-3);
}
#endif

TEST_CASE("default quality: a thick-slice CT head's bone lit through the medium along the light", "[device][quality]") {
  // scenes/ct_head.json (procedural, 1.5 x 1.5 x 4 mm, skull opaque under its bone TF) at
  // 40x40 against the reference at a quarter of the smallest voxel. The light's last half
  // slab carried with the sample's own extinction drew rings where the planes cut the
  // bone's surface; sampled along the light (kernels/slice.cl carried_extinction) the error
  // halves. Measured: 2.53e-3; with the sample's own extinction 5.10e-3.
  const double e = default_quality_error("ct_head.json", 40);
  WARN("thick-slice CT head at the default quality: RMS " << e << " against the reference");
  CHECK(e <= 3.2e-3);
}

TEST_CASE("quality.sub_samples: a thick-slice CT head's opaque segments integrated by sub-samples", "[device][quality]") {
  // The same head pre-integrated. An opaque segment (bone, or the bone's surface crossing
  // it) lit once at its middle with one segment-wide colour put the emission at the wrong
  // depth of a light that falls off within the segment; sub-samples along it, each lit
  // through its own stretch of light path (kernels/slice.cl sub_sampled_segment), halve
  // the error. Measured: 2.28e-3 and 1.16e-3.
  const double plain = default_quality_error("ct_head.json", 40, "", 1);
  const double sub = default_quality_error("ct_head.json", 40, "", 4);
  WARN("thick-slice CT head pre-integrated: RMS " << plain << ", with 4 sub-samples " << sub);
  CHECK(sub <= 0.65 * plain);
}
