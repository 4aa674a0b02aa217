// Device tests of translucency in the half-angle slicer (SPEC §2b; kernels/scattering.h):
// convergence to the reference's independent solver (host/methods/scattered_light.h) in
// every view/light configuration, the 90-degree switch of slicing order included; every
// vector width alike; albedo 0 the shadows-only image bit for bit; the spread steps'
// count and weights; splits without spread equal to one brick, with spread refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>

#include "host/core/error.h"
#include "host/slicing/frame_setup.h"
#include "host/slicing/spread_steps.h"
#include "tests/test_scenes.h"
#include "tests/test_volumes.h"

using namespace dtvr;
using namespace dtvr::testing;

namespace {

struct Errors {
  double effect, e1, e2, e3;  // scattering's own change; slicer errors coarse to fine
};

// The slicer against the reference at spacing 1/0.5/0.25 voxel and light 32/64/128.
Errors slicer_errors(const Volume& volume, const ViewLight& vl, double spread) {
  ReferenceOptions ro;
  ro.eye_step = 0.1;
  ro.light_step = 0.1;
  ro.scattering.step = 0.25;
  Scene scene = make_case_scene(volume, vl, 40, 40);
  turn_on_scattering(scene, spread);
  const Image ref = render_reference(scene, volume, ro);
  Scene plain = scene;
  plain.light.scattering = Scattering{};
  Errors e;
  e.effect = image_difference(render_reference(plain, volume, ro), ref).rms;
  e.e1 = image_difference(render_slicing(scene, volume, 1.0, 32), ref).rms;
  e.e2 = image_difference(render_slicing(scene, volume, 0.5, 64), ref).rms;
  e.e3 = image_difference(render_slicing(scene, volume, 0.25, 128), ref).rms;
  WARN(vl.name << ", spread " << spread << ": scattering changes the image by RMS " << e.effect
               << "; slicer RMS error at spacing 1/0.5/0.25, light 32/64/128: " << e.e1 << " " << e.e2 << " "
               << e.e3);
  return e;
}

void check_converges(const Errors& e) {
  CHECK(e.effect > 10 * e.e3);  // scattering matters here, or the test would pass without it
  CHECK(e.e2 < 0.75 * e.e1);
  CHECK(e.e3 < 0.75 * e.e2);
  CHECK(e.e3 < 1e-3);
}

bool planes_follow_light(const Volume& volume, const ViewLight& vl) {
  Scene s = make_case_scene(volume, vl, 8, 8);
  turn_on_scattering(s, 2.0);
  const FrameSetup f = make_frame_setup(s, volume);
  return glm::dot(f.slices.normal, f.slices.light_dir) > 1.0 - 1e-12;
}

}  // namespace

TEST_CASE("spread steps: convex weights, an even count, none without spread", "[scattering]") {
  const SpreadSteps none = spread_steps(0.0, 0.5, 0.3, 0.3, 1.0);
  CHECK(none.steps == 0);
  CHECK(spread_steps(2.0, 0.5, 0.3, 0.3, 0.0).steps == 0);
  for (double sigma : {0.01, 0.4, 3.0, 13.8})
    for (double du : {0.2, 0.5, 1.3}) {
      const SpreadSteps s = spread_steps(2.0, 0.5, du, 0.7 * du, sigma);
      INFO("sigma " << sigma << " du " << du);
      CHECK(s.steps >= 2);
      CHECK(s.steps % 2 == 0);
      CHECK(2.0 * sigma * (s.weight_u + s.weight_v) <= 1.0 + 1e-12);  // every step convex
      // The steps add up to the whole slice's sideways variance: spread^2 light_step sigma.
      CHECK(2.0 * s.steps * s.weight_u * du * du == Approx(4.0 * 0.5));
      // and no more steps than needed (halving them would break convexity)
      if (s.steps > 2) CHECK(2.0 * sigma * 2.0 * (s.weight_u + s.weight_v) > 1.0);
    }
}

TEST_CASE("spread steps: launches of the fused kernel take them all, at most a block each, as few as that allows",
          "[scattering]") {
  CHECK(spread_launches(0, 8).empty());
  for (int block : {1, 3, 8, 16})
    for (int steps = 2; steps <= 40; steps += 2) {
      INFO("steps " << steps << " block " << block);
      const std::vector<int> l = spread_launches(steps, block);
      int sum = 0;
      for (int k : l) {
        CHECK(k >= 1);
        CHECK(k <= block);
        CHECK(k >= l.front() - 1);  // shared out evenly
        sum += k;
      }
      CHECK(sum == steps);
      CHECK(steps > int(l.size() - 1) * block);  // one launch fewer would need more than a block in one
    }
  CHECK(spread_launches(12, 16) == std::vector<int>{12});
  CHECK(spread_launches(12, 8) == std::vector<int>{6, 6});
  CHECK(spread_launches(4, 16) == std::vector<int>{4});
}

// Without spread (chromatic, forward-scattered light only) every configuration converges,
// the half-angle planes and the 90-degree switch included.
TEST_CASE("slicer with scattering without spread: converges to the reference in every view/light configuration",
          "[device][convergence][scattering]") {
  const Volume volume = blob_volume(20);
  for (const ViewLight& vl : view_light_cases())
    SECTION(vl.name) { check_converges(slicer_errors(volume, vl, 0.0)); }
}

// With spread the planes turn perpendicular to the light wherever the eye still crosses
// them well (slice_geometry.h, SliceOrientation): there the slicer converges; within 24
// degrees of the view's perpendicular the planes stay half-angle ones, and the spread
// between texels at different depths along the light leaves a bias (measured up to
// 2.2e-3 RMS, 5% of scattering's effect), bounded here.
TEST_CASE("slicer with scattering and spread: converges where the planes follow the light, bounded elsewhere",
          "[device][convergence][scattering]") {
  const Volume volume = blob_volume(20);
  std::vector<ViewLight> cases = view_light_cases();
  cases.push_back({"side light 40deg", glm::dvec3(0.3, 1.0, -0.2), at_angle(-glm::dvec3(0.3, 1.0, -0.2), {0, 0, 1}, 40)});
  cases.push_back({"backlit 30deg", glm::dvec3(0.3, 1.0, -0.2), at_angle(glm::dvec3(0.3, 1.0, -0.2), {1, 0, 0}, 30)});
  // Six of them have planes along the light: the light in front, behind, and 30-60
  // degrees off the view's axis, orthographic and perspective.
  const std::set<std::string> along = {"headlight", "side light 60deg", "backlit", "perspective far",
                                       "side light 40deg", "backlit 30deg"};
  for (const ViewLight& vl : cases)
    SECTION(vl.name) {
      REQUIRE(planes_follow_light(volume, vl) == (along.count(vl.name) == 1));
      const Errors e = slicer_errors(volume, vl, 2.0);
      if (along.count(vl.name)) {
        check_converges(e);
      } else {
        CHECK(e.effect > 10 * e.e3);
        CHECK(e.e3 < 3e-3);
      }
    }
}

TEST_CASE("slicer with scattering: every vector width renders the same image", "[device][scattering]") {
  const Volume volume = blob_volume(20);
  for (const ViewLight& vl : view_light_cases()) {
    Scene s = make_case_scene(volume, vl, 37, 29);  // widths that end rows mid-vector
    turn_on_scattering(s, 2.0);
    s.quality.early_termination = true;
    const std::array<Image, 4> images = render_every_width(s, volume, RenderOptions{});
    INFO(vl.name);
    for (int i = 1; i < 4; ++i) CHECK(image_difference(images[0], images[i]).max_abs <= 1e-5);
  }
}

TEST_CASE("slicer with scattering: albedo 0 is the shadows-only image, bit for bit", "[device][scattering]") {
  const Volume volume = blob_volume(20);
  const Scene plain = make_case_scene(volume, view_light_cases()[1], 40, 40);
  Scene zero = plain;
  turn_on_scattering(zero, 2.0);
  zero.light.scattering.albedo = 0.0;
  Scene on = zero;
  on.light.scattering.albedo = 0.8;
  RenderOptions o;
  const Image a = render(plain, volume, o).image, b = render(zero, volume, o).image;
  CHECK(a.rgba == b.rgba);
  CHECK(image_difference(a, render(on, volume, o).image).max_abs > 1e-3);
}

TEST_CASE("slicer with scattering: the 90-degree switch of slicing order is continuous",
          "[device][scattering]") {
  // Light at 89 and 91 degrees from the view: the slices are swept front to back for the
  // eye on one side and back to front on the other; the two images must differ only by
  // the small turn of the light, as the reference's do.
  const Volume volume = blob_volume(20);
  ReferenceOptions ro;
  ro.scattering.step = 0.25;
  Image slicer[2], reference[2];
  for (int i = 0; i < 2; ++i) {
    Scene s = light_angle_scene(volume, i == 0 ? 89.0 : 91.0, 40);
    turn_on_scattering(s, 2.0);
    slicer[i] = render_slicing(s, volume, 0.25, 128);
    reference[i] = render_reference(s, volume, ro);
    INFO("light at " << (i == 0 ? 89 : 91) << " degrees");
    // Half-angle planes here (the eye would cross planes along the light edge-on): the
    // spread's bias of the test above, no more.
    CHECK(image_difference(slicer[i], reference[i]).rms < 3e-3);
  }
  const double jump = image_difference(slicer[0], slicer[1]).rms;
  const double turn = image_difference(reference[0], reference[1]).rms;
  INFO("slicer change " << jump << ", reference change " << turn);
  CHECK(jump < 2.0 * turn + 5e-4);
}

// Every split of every view/light case against the single brick, with scattering of
// `spread`: within float rounding (SPEC §6 asks 1e-4).
static void check_splits_render_single_brick(double spread) {
  const Volume volume = blob_volume(20);
  for (const ViewLight& vl : view_light_cases()) {
    Scene s = make_case_scene(volume, vl, 36, 30);
    turn_on_scattering(s, spread);
    const Image single = render(s, volume, RenderOptions{}).image;
    for (const glm::ivec3& split : {glm::ivec3(2, 1, 1), glm::ivec3(1, 3, 2), glm::ivec3(2, 2, 2)}) {
      s.distribution.bricks = split;
      const double diff = image_difference(render(s, volume, RenderOptions{}).image, single).max_abs;
      INFO(vl.name << ", split " << split.x << "x" << split.y << "x" << split.z << ": max difference " << diff);
      CHECK(diff <= 1e-5);
    }
  }
}

// Without spread each brick's shadow map says what it does to the scattered light along
// each ray (Plane: T and the light it scatters), and the receiver composes the maps in
// their order along the light.
TEST_CASE("slicer with scattering without spread: every split renders the single-brick image",
          "[device][scattering][distribution]") {
  check_splits_render_single_brick(0.0);
}

// With spread, the exact scheme has each brick sweep the light from the volume's first
// plane itself (FrameSetup::light_from_volume_start): the single brick's light over the
// planes up to each brick's last one, on both sides of the 90-degree switch, backlit and
// in perspective, with planes along the light and half-angle ones.
TEST_CASE("slicer with scattering and spread: every split renders the single-brick image",
          "[device][scattering][distribution]") {
  check_splits_render_single_brick(2.0);
}

// Translucency with the slicer's other modes: empty-space skipping leaves out only
// samples of extinction 0, so it changes nothing (bit for bit here too); pre-integrated
// classification and 16-bit buffers stay within their own error of the plain image.
TEST_CASE("slicer with scattering: skipping, pre-integration and float16 buffers", "[device][scattering]") {
  Volume volume = zero_x_range(blob_volume(20), 0, 7);  // an empty region for skipping
  for (double spread : {0.0, 2.0}) {
    Scene s = make_case_scene(volume, view_light_cases()[1], 40, 40);
    turn_on_scattering(s, spread);
    s.quality.slice_spacing = 0.25;
    s.quality.light_resolution = 128;
    RenderOptions plain, no_skip, half;
    no_skip.distributed.brick.skip_empty = false;
    half.distributed.brick.half_buffers = true;
    const Image a = render(s, volume, plain).image;
    INFO("spread " << spread);
    CHECK(a.rgba == render(s, volume, no_skip).image.rgba);
    CHECK(image_difference(a, render(s, volume, half).image).rms < 2e-3);
    Scene pre = s;
    pre.quality.preintegrated = true;
    CHECK(image_difference(a, render(pre, volume, plain).image).rms < 1e-3);
  }
}

// A denser medium (opacity up to 0.9 a voxel) needs many spread steps a slice (tens at
// the finest setting here) and spreads much of its light out across the volume box's
// sides: the slicer converges to the reference. (With the light buffer's edge taken as a
// mirror rather than as the box's unlit outside, S = 0, the backlit case stalled at
// 1.2e-3: the reason the spread's neighbours past the edge hold 0.)
TEST_CASE("slicer with scattering: a dense medium with spread converges",
          "[device][convergence][scattering]") {
  const Volume volume = blob_volume(20);
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = 0.05;
  ro.scattering.step = 0.125;
  for (int c : {0, 4}) {  // headlight, backlit: planes along the light
    const ViewLight vl = view_light_cases()[c];
    SECTION(vl.name) {
      Scene scene = make_case_scene(volume, vl, 32, 32);
      set_near_transparent_tf(scene, 0.9);
      turn_on_scattering(scene, 2.0);
      const Image ref = render_reference(scene, volume, ro);
      // The reference's own error: its change when its steps double (an upper bound).
      ReferenceOptions coarse = ro;
      coarse.eye_step = coarse.light_step = 0.1;
      coarse.scattering.step = 0.25;
      const double ref_change = image_difference(render_reference(scene, volume, coarse), ref).rms;
      const double e1 = image_difference(render_slicing(scene, volume, 1.0, 32), ref).rms;
      const double e2 = image_difference(render_slicing(scene, volume, 0.5, 64), ref).rms;
      const double e3 = image_difference(render_slicing(scene, volume, 0.25, 128), ref).rms;
      WARN(vl.name << ", dense medium: RMS error " << e1 << " " << e2 << " " << e3
                   << " (the reference changes by " << ref_change << " when its steps double)");
      CHECK(e2 < 0.75 * e1);
      CHECK(e3 < 0.75 * e2);
      CHECK(e3 > 2.0 * ref_change);  // the reference is accurate enough to tell
    }
  }
}

// The paper's cheaper scheme (--scattering-split local): only T crosses bricks, so a
// split renders with any spread, and loses the scattered light that enters a brick from
// the bricks before it: the seams the exact scheme does not have.
TEST_CASE("slicer with scattering: the local scheme renders splits with seams", "[device][scattering][distribution]") {
  const Volume volume = blob_volume(20);
  Scene s = make_case_scene(volume, view_light_cases()[1], 36, 30);
  turn_on_scattering(s, 0.0);
  const Image single = render(s, volume, RenderOptions{}).image;
  s.distribution.bricks = {2, 2, 1};
  RenderOptions local;
  local.distributed.local_scattering = true;
  const double exact_diff = image_difference(render(s, volume, RenderOptions{}).image, single).max_abs;
  const double local_diff = image_difference(render(s, volume, local).image, single).max_abs;
  INFO("exact " << exact_diff << ", local " << local_diff);
  CHECK(exact_diff <= 1e-5);
  CHECK(local_diff > 1e-2);
  turn_on_scattering(s, 2.0);  // with spread: the exact scheme sweeps from the volume's start
  s.distribution.bricks = {1, 1, 1};
  const Image single_spread = render(s, volume, RenderOptions{}).image;
  s.distribution.bricks = {2, 2, 1};
  const double exact_spread = image_difference(render(s, volume, RenderOptions{}).image, single_spread).max_abs;
  const double local_spread = image_difference(render(s, volume, local).image, single_spread).max_abs;
  INFO("with spread: exact " << exact_spread << ", local " << local_spread);
  CHECK(exact_spread <= 1e-5);
  CHECK(local_spread > 1e-2);
}
