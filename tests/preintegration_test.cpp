// Pre-integrated classification in the slicer (quality.preintegrated; kernels/sampling.h):
// off leaves the image as it was, on converges to the reference integral of SPEC §2 and
// beats point sampling on a narrow TF spike, every vector width (1 and 16 lanes) agrees,
// and a brick split stays within the bound that the point-classified first sample of
// every ray in every brick allows.
#include <catch2/catch.hpp>

#include "tests/test_scenes.h"

using namespace dtvr;
using namespace dtvr::testing;

namespace {

Image render_with(Scene s, const Volume& v, bool preintegrated, double spacing, int vector_width = 0,
                  const glm::ivec3& bricks = {1, 1, 1}, bool half_buffers = false) {
  s.quality.preintegrated = preintegrated;
  s.quality.slice_spacing = spacing;
  s.distribution.bricks = bricks;
  RenderOptions o;
  o.distributed.brick.vector_width = vector_width;
  o.distributed.brick.half_buffers = half_buffers;
  return render(s, v, o).image;
}

Image reference(const Scene& s, const Volume& v, double step) {
  ReferenceOptions o;
  o.eye_step = o.light_step = step;
  return render_reference(s, v, o);
}

bool identical(const Image& a, const Image& b) { return a.rgba == b.rgba; }

// The radial field: a TF value x is the sphere of radius (1 - x) * n / 2.
Volume radial() { return radial_volume(32); }

}  // namespace

TEST_CASE("preintegration: off renders exactly the image of the default", "[device][preintegration]") {
  const Volume v = stability_blobs(24);
  Scene s = make_scene(v, stability_view(), glm::dvec3(0.4, -0.6, 0.7), 40, 40);
  REQUIRE_FALSE(s.quality.preintegrated);  // the default is off
  Scene explicit_off = s;
  explicit_off.quality.preintegrated = false;
  RenderOptions o;
  const Image by_default = render(s, v, o).image;
  CHECK(identical(render(explicit_off, v, o).image, by_default));
  // On is a different image (the option reaches the kernels), and one renderer that
  // switches on and back off again renders the default image bit for bit.
  Scene on = s;
  on.quality.preintegrated = true;
  DistributedRenderer r(nullptr, v, s.distribution.bricks, o.distributed);
  const Image first_off = r.render(s, nullptr);
  const Image with_on = r.render(on, nullptr);
  const Image again_off = r.render(s, nullptr);
  CHECK(identical(first_off, by_default));
  CHECK(identical(again_off, by_default));
  CHECK(image_difference(with_on, by_default).max_abs > 1e-4);
}

TEST_CASE("preintegration: converges to the reference as the spacing halves", "[device][preintegration]") {
  // A smooth TF: the error falls by at least 0.7 per halving (measured 0.3-0.5 with the
  // light midpoint rule, 0.5 without: first order, like post-classification), and the
  // midpoint rule still pays (measured 8-12x lower error than without it).
  const Volume v = stability_blobs(24);
  Scene s = make_scene(v, stability_view(), glm::dvec3(0.4, -0.6, 0.7), 40, 40);
  s.quality.light_resolution = 128;
  const Image ref = reference(s, v, 0.05);
  std::vector<double> with_midpoint, without;
  for (double spacing : {1.0, 0.5, 0.25}) {
    with_midpoint.push_back(relative_rms(render_with(s, v, true, spacing), ref));
    Scene lagging = s;
    lagging.quality.light_midpoint = false;
    without.push_back(relative_rms(render_with(lagging, v, true, spacing), ref));
  }
  for (size_t i = 0; i < with_midpoint.size(); ++i) {
    INFO("spacing " << (1.0 / (1 << i)) << ": relative RMS " << with_midpoint[i] << " with the light midpoint rule, "
                    << without[i] << " without");
    if (i > 0) {
      CHECK(with_midpoint[i] < 0.7 * with_midpoint[i - 1]);
      CHECK(without[i] < 0.7 * without[i - 1]);
    }
    CHECK(with_midpoint[i] < 0.5 * without[i]);
  }
}

TEST_CASE("preintegration: a narrow TF spike is not stepped over", "[device][preintegration]") {
  // A spike 0.02 wide on the radial field: a shell 0.32 voxel thick, which point samples
  // 0.5 apart alias (relative RMS 0.40 measured) and pre-integration classifies exactly
  // but for the linear scalar between samples (0.021): 19x lower. Lit (ambient 0.3, light
  // buffer 64 texels), at spacing 1: 7.3x lower, the rest being the light buffer's own
  // error. The bounds, 8x and 4x, leave about a factor 2 below the measurements.
  const Volume v = radial();
  Scene s = make_scene(v, stability_view(), glm::dvec3(0.4, -0.6, 0.7), 40, 40);
  set_spike_tf(s, 0.5, 0.02, 0.5);
  struct Case {
    double ambient, spacing, k;
  };
  for (const Case& c : {Case{1.0, 0.5, 8.0}, Case{0.3, 1.0, 4.0}}) {
    s.light.ambient = c.ambient;
    const Image ref = reference(s, v, 0.02);
    const double point = relative_rms(render_with(s, v, false, c.spacing), ref);
    const double pre = relative_rms(render_with(s, v, true, c.spacing), ref);
    INFO("ambient " << c.ambient << ", spacing " << c.spacing << ": relative RMS " << point
                    << " post-classified, " << pre << " pre-integrated");
    CHECK(pre * c.k <= point);
  }
}

TEST_CASE("preintegration: scalar and 16-lane kernels agree, in float and half buffers", "[device][preintegration]") {
  // The same arithmetic lane by lane: measured 6e-8. Half buffers round the previous
  // sample's TF coordinate to 11 bits as well as the accumulators: measured 1.7e-3 from
  // float, the size of the half-buffer error without pre-integration.
  const Volume v = stability_blobs(24);
  for (bool spike : {false, true}) {
    Scene s = make_scene(v, stability_view(), glm::dvec3(0.4, -0.6, 0.7), 40, 40);
    if (spike) set_spike_tf(s, 0.5, 0.05, 0.5);
    INFO((spike ? "spike TF" : "smooth TF"));
    const Image w1 = render_with(s, v, true, 0.5, 1), w16 = render_with(s, v, true, 0.5, 16);
    CHECK(image_difference(w1, w16).max_abs <= 1e-5);
    // The scalar kernels' ghost-voxel path for first samples in a brick (SPEC 6's bound).
    CHECK(image_difference(render_with(s, v, true, 0.5, 1, {2, 2, 1}), w16).max_abs <= 1e-4);
    const Image h1 = render_with(s, v, true, 0.5, 1, {1, 1, 1}, true);
    const Image h16 = render_with(s, v, true, 0.5, 16, {1, 1, 1}, true);
    CHECK(image_difference(h1, h16).max_abs <= 1e-5);
    CHECK(image_difference(h16, w16).max_abs <= 5e-3);
  }
}

TEST_CASE("preintegration: brick splits render the single-brick image", "[device][preintegration]") {
  // A ray's first sample in a brick takes its previous plane's sample from the ghost
  // voxels (kernels/sampling.h), so every segment is classified as in the single brick
  // and SPEC 6's 1e-4 holds (measured: 3e-6, float rounding of the plane positions).
  // Early termination on: within its thresholds (0.001 opacity left, 0.001 light) of off.
  const Volume v = stability_blobs(24);
  for (const ViewLight& vl : view_light_cases()) {
    if (vl.name != "side light 60deg" && vl.name != "light at 91deg" && vl.name != "perspective close") continue;
    for (bool spike : {false, true}) {
      Scene s = make_case_scene(v, vl, 36, 32);
      if (spike) set_spike_tf(s, 0.5, 0.05, 0.5);
      const Image single = render_with(s, v, true, 0.5);
      for (const glm::ivec3& split : {glm::ivec3(2, 1, 1), glm::ivec3(2, 2, 2)}) {
        INFO(vl.name << (spike ? ", spike TF" : ", smooth TF") << ", split " << split.x << "x" << split.y << "x"
                     << split.z);
        CHECK(image_difference(render_with(s, v, true, 0.5, 0, split), single).max_abs <= 1e-4);
      }
      Scene terminated = s;
      terminated.quality.early_termination = true;
      INFO(vl.name << " with early termination");
      CHECK(image_difference(render_with(terminated, v, true, 0.5, 0, {2, 1, 1}), single).max_abs <= 0.002);
    }
  }
}

namespace {

// Two balls in opposite corners of a volume whose background varies but stays below what
// the TF shows: rays that pass both are left out of the launches in between and keep a
// previous sample older than the previous plane's (harmless: preintegration_margin in
// host/slicing/segment_length.h).
Volume two_balls() {
  return float_volume({40, 36, 32}, glm::dvec3(1.0), [](int i, int j, int k) {
    auto bump = [&](double x, double y, double z) {
      return std::exp(-((i - x) * (i - x) + (j - y) * (j - y) + (k - z) * (k - z)) / 20.0);
    };
    return 0.25 * (i + j + k) / 105.0 + 0.75 * (bump(9, 8, 7) + bump(30, 27, 24));
  });
}

// A hard step across y from 0.1 to 0.9 in the middle of a cell (voxels 27 | 28, cell
// 3 = u in [23, 31)): with a TF spike at 0.5 only that cell is visible, and at a spacing
// of 8 voxels many segments cross it with both ends in hidden cells (without the visible
// cells grown by a segment, skipping loses them: measured up to 0.6 in the image).
Volume step_across_y() {
  return float_volume({24, 64, 24}, glm::dvec3(1.0), [](int, int j, int) { return j < 28 ? 0.1 : 0.9; });
}

}  // namespace

TEST_CASE("preintegration: empty-space skipping gives the same image with fewer work-items", "[device][preintegration]") {
  // Skipping leaves out only segments of opacity 0, so the images agree to float rounding:
  // the same 1e-6 as the plain path in slicer_test.cpp (measured: bit for bit), in float
  // and half buffers.
  struct Case {
    const char* name;
    Volume volume;
    double spacing;
    bool spike;
  };
  struct Config {
    int width;
    glm::ivec3 split;
    bool half;
  };
  const Case cases[] = {{"two balls", two_balls(), 0.5, false}, {"step under a spike", step_across_y(), 8.0, true}};
  for (const Case& c : cases) {
    for (const ViewLight& vl : view_light_cases()) {
      // (A close perspective eye sees the step's planes at up to 90 degrees: its rays'
      // segments are unbounded, and skipping grows to the whole volume.)
      if (vl.name != "headlight" && vl.name != "side light 60deg" && vl.name != "light at 91deg" &&
          vl.name != "octant -x-y-z" && vl.name != "perspective far" &&
          !(vl.name == "perspective close" && !c.spike))
        continue;
      Scene s = make_case_scene(c.volume, vl, 40, 40);
      if (c.spike) set_spike_tf(s, 0.5, 0.1, 0.5);
      else s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.3, 1, 1, 1, 0.0}, {1.0, 1, 0.7, 0.4, 0.2}};
      s.quality.preintegrated = true;
      s.quality.slice_spacing = c.spacing;
      for (const Config& k : {Config{1, {1, 1, 1}, false}, Config{1, {2, 2, 1}, false}, Config{16, {1, 1, 1}, false},
                              Config{16, {2, 2, 1}, false}, Config{16, {1, 1, 1}, true}}) {
        s.distribution.bricks = k.split;
        RenderOptions on, off;
        on.distributed.brick.vector_width = off.distributed.brick.vector_width = k.width;
        on.distributed.brick.half_buffers = off.distributed.brick.half_buffers = k.half;
        off.distributed.brick.skip_empty = false;
        const RenderResult a = render(s, c.volume, on), b = render(s, c.volume, off);
        const double skipped = a.stats["render_pass"]["eye_work_items"].get<double>(),
                     all = b.stats["render_pass"]["eye_work_items"].get<double>();
        INFO(c.name << ", " << vl.name << ", vector width " << k.width << (k.half ? ", half" : "") << ", " << k.split.x
                    << "x" << k.split.y << "x" << k.split.z << ": max difference "
                    << image_difference(a.image, b.image).max_abs << ", eye work-items " << skipped << " of " << all);
        CHECK(image_difference(a.image, b.image).max_abs <= 1e-6);
        CHECK(skipped < 0.9 * all);
        // The segments matter here: pre-integration's image is not the point-sampled one.
        if (k.width == 16 && k.split.x == 1 && !k.half)
          CHECK(image_difference(b.image, render_with(s, c.volume, false, c.spacing, 16)).max_abs > 1e-3);
      }
    }
  }
}

TEST_CASE("preintegration: opaque segments' sub-samples are seam-free, off when 1, closer to the integral", "[device][preintegration]") {
  // quality.sub_samples (kernels/slice.cl sub_sampled_segment): the near-opaque TF of the
  // stability cases, where most visible segments are above the 0.01 threshold. A split
  // samples and lights every sub-sample as the single brick does (the ghost reaches half
  // a light step further back along the light: light_carry_reach), 1 is the plain
  // pre-integrated image bit for bit, and 4 sub-samples come closer to the reference at
  // a coarse spacing (measured at one voxel, plain against 4 sub-samples: 9.6e-3 / 4.6e-3,
  // 1.50e-2 / 3.7e-3 and 1.52e-2 / 3.1e-3 in the three cases).
  const Volume v = stability_blobs(24);
  for (const ViewLight& vl : view_light_cases()) {
    if (vl.name != "side light 60deg" && vl.name != "light at 91deg" && vl.name != "perspective close") continue;
    INFO(vl.name);
    Scene s = make_case_scene(v, vl, 36, 32);
    set_near_opaque_tf(s, 1.0);
    const Image plain = render_with(s, v, true, 1.0);
    Scene one = s;
    one.quality.sub_samples = 1;
    CHECK(identical(render_with(one, v, true, 1.0), plain));
    Scene sub = s;
    sub.quality.sub_samples = 4;
    const Image single = render_with(sub, v, true, 1.0);
    for (const glm::ivec3& split : {glm::ivec3(2, 1, 1), glm::ivec3(2, 2, 2)}) {
      INFO("split " << split.x << "x" << split.y << "x" << split.z);
      CHECK(image_difference(render_with(sub, v, true, 1.0, 0, split), single).max_abs <= 1e-4);
    }
    const Image ref = reference(s, v, 0.125);
    const double e_plain = image_difference(plain, ref).rms, e_sub = image_difference(single, ref).rms;
    WARN(vl.name << ": RMS plain " << e_plain << ", 4 sub-samples " << e_sub);
    CHECK(e_sub < 0.8 * e_plain);
  }
}
