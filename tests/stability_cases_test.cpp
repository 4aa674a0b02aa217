// Stability of half-angle slicing where it is known to fail (issue 4, item 3), one case
// each: the light almost parallel and almost antiparallel to the view, grazing views of
// a thin slab, near-opaque and near-transparent transfer functions, a narrow TF spike,
// many thin and empty bricks, and a perspective eye close to and inside the volume.
// Every bound is a measured number times a margin (the measurement is quoted beside it,
// 2-core PoCL 3.1 pthread device), and each says what breaking would look like.
// Checked by running the suite on modified kernels (DTVR_KERNEL_DIR): without the light
// midpoint (`exp(-sigma * light_half_step)` -> 1) the slab, opaque and close-eye bounds
// fail (1.3-4.9x over their bounds); without the per-ray opacity correction (`spacing / |dn|`
// -> `spacing`) the slab and opaque bounds fail; with alpha = -expm1(-sigma h) (the fix
// the near-transparent case points to) every case still passes.
// `dtvr-bench stability` sweeps the same cases (bench/results/stability.png).
#include <catch2/catch.hpp>

#include "tests/test_scenes.h"

using namespace dtvr;
using namespace dtvr::testing;

namespace {

Image reference(const Scene& s, const Volume& v, double eye_step, double light_step) {
  ReferenceOptions o;
  o.eye_step = eye_step;
  o.light_step = light_step;
  o.threads = 2;
  return render_reference(s, v, o);
}

Image slicing(Scene s, const Volume& v, double spacing, int light_res, bool early_termination = false) {
  s.quality.early_termination = early_termination;
  return render_slicing(s, v, spacing, light_res);
}

}  // namespace

TEST_CASE("stability: light almost parallel and antiparallel to the view", "[device][stability-cases]") {
  const Volume volume = stability_blobs(24);
  auto error_at = [&](double deg) {
    const Scene s = light_angle_scene(volume, deg, 40);
    const Image img = slicing(s, volume, 0.5, 96);
    INFO("light at " << deg << " deg from the view");
    REQUIRE(all_finite(img));
    return image_difference(img, reference(s, volume, 0.25, 0.25)).rms;
  };
  // 0 deg: the light faces the eye (p = -d); 180: it comes from behind the viewer (p = d).
  // Kniss's half vector normalize(d + p) vanishes at 0 deg and turns by up to 90 deg per
  // degree of light near it; dtvr slices along normalize(p - d) there (back to front),
  // which tends to -d, so both ends are as well conditioned as 45 and 135 deg. Measured
  // (40 px, spacing 0.5, light 96): errors 0.88-1.06 x those at 45 / 135 deg (2.7e-4 /
  // 2.8e-4). k = 1.5: slices tilted by the degenerate half vector would put the eye
  // samples up to spacing / cos(45 deg + 45 deg) apart, many times the error.
  const double well_back = error_at(45), well_front = error_at(135);
  for (double deg : {0.0, 0.5, 2.0}) {
    const double e = error_at(deg);
    WARN("light " << deg << " deg: rms error " << e << " (45 deg: " << well_back << ")");
    CHECK(e <= 1.5 * well_back);
  }
  for (double deg : {178.0, 179.5, 180.0}) {
    const double e = error_at(deg);
    WARN("light " << deg << " deg: rms error " << e << " (135 deg: " << well_front << ")");
    CHECK(e <= 1.5 * well_front);
  }
}

TEST_CASE("stability: grazing views of a thin slab", "[device][stability-cases]") {
  // A 3-voxel plate seen 70..89 deg from its normal (40 px, light 128). Measured: RMS
  // error 1.9e-3..8.7e-3 at spacing 0.5, halving with the spacing at 70..85 deg (ratios
  // 0.50-0.56: first order, the plate's faces are one-voxel ramps); at 89 deg 1.9e-3 and
  // 1.6e-3, near what is left at finer spacings (before the light's carried extinction was
  // sampled along the light, kernels/slice.cl, 4.3e-3 and 2.0e-3); the image's Laplacian energy is
  // 1.0-1.5x the reference's at spacing 0.5, worst at 70 deg. Slice-aliasing stripes
  // (each ray crossing the plate in a number of samples that jumps between pixels) raise
  // it: 3.5x at spacing 1 and 6.8x at spacing 2 for 70 deg, so the bound 2 holds only
  // while the slices resolve the plate. At 89 deg the rays cross 50+ voxels of plate and
  // the stripes vanish again (0.96-1.0x at every spacing).
  const int thickness = 3;
  const Volume slab = thin_slab_volume(48, 8, thickness);
  for (double deg : {70.0, 80.0, 85.0, 89.0}) {
    const Scene s = grazing_slab_scene(slab, thickness, deg, 40);
    const Image ref = reference(s, slab, 0.125, 0.125);
    const Image coarse = slicing(s, slab, 0.5, 128), fine = slicing(s, slab, 0.25, 128);
    REQUIRE(all_finite(coarse));
    const double e_coarse = image_difference(coarse, ref).rms, e_fine = image_difference(fine, ref).rms;
    const double hf = high_frequency_energy(coarse) / high_frequency_energy(ref);
    WARN(deg << " deg from the normal: rms error " << e_coarse << " (spacing 0.5), " << e_fine
             << " (0.25); high-frequency energy / reference's " << hf);
    CHECK(e_coarse <= 0.018);
    CHECK(e_fine <= (deg < 89.0 ? 0.65 : 0.9) * e_coarse);
    CHECK(hf <= 2.0);
    if (deg == 70.0) {
      // The measure sees stripes where they are: slices 2 voxels apart.
      const double striped = high_frequency_energy(slicing(s, slab, 2.0, 128)) / high_frequency_energy(ref);
      WARN("70 deg, spacing 2: high-frequency energy / reference's " << striped);
      CHECK(striped > 3.0);
    }
  }
}

TEST_CASE("stability: near-opaque transfer function", "[device][stability-cases]") {
  // Opacity 1 per voxel (sigma 13.8 / voxel, alpha 0.999 per 0.5-voxel sample), 40 px,
  // light 128. Measured RMS error 3.6e-3 (spacing 0.5) and 2.3e-3 (0.25); bounds 2x. It
  // was 1.01e-2 and 4.3e-3, first order, while the light's last half slab took the
  // sample's own extinction (kernels/slice.cl carried_extinction): at an opaque surface
  // that put the surface within a sample of where it is. Early termination
  // (eye at A > 0.999, light below T 0.001; host/slicing/frame_setup.h) changes pixels by
  // at most the 0.0011 the thresholds allow (as in tests/distribution_test.cpp).
  const Volume volume = stability_blobs(24);
  Scene s = light_angle_scene(volume, 120, 40);
  set_near_opaque_tf(s, 1.0);
  const Image ref = reference(s, volume, 0.0625, 0.0625);
  double e[2];
  for (int i = 0; i < 2; ++i) {
    const double spacing = i == 0 ? 0.5 : 0.25;
    const Image off = slicing(s, volume, spacing, 128), on = slicing(s, volume, spacing, 128, true);
    REQUIRE(all_finite(off));
    REQUIRE(all_finite(on));
    e[i] = image_difference(off, ref).rms;
    const double et = image_difference(on, off).max_abs;
    WARN("near-opaque, spacing " << spacing << ": rms error " << e[i] << ", early termination changes "
                                 << et << " at most");
    CHECK(et <= 0.0011);
  }
  CHECK(e[0] <= 0.0072);
  CHECK(e[1] <= 0.0047);
  CHECK(e[1] <= 0.8 * e[0]);
  // sigma = 1.4e5 / voxel: exp(-sigma * step) underflows in float32. No NaN, no inf, and
  // early termination still agrees (measured 3.3e-6). (Against the reference this case
  // converges in neither: both would need steps below 1 / sigma; see docs/accuracy.md.)
  set_near_opaque_tf(s, 1e-4);
  const Image extreme = slicing(s, volume, 0.5, 64);
  CHECK(all_finite(extreme));
  CHECK(image_difference(extreme, slicing(s, volume, 0.5, 64, true)).max_abs <= 0.011);
}

TEST_CASE("stability: near-transparent transfer function with very fine slicing", "[device][stability-cases]") {
  // Opacity <= 0.002 per voxel, ambient 1 (so the light cannot matter), 40 px: the float32
  // slicer against the double reference, relative RMS error. With alpha = 1 - exp(-sigma h)
  // it GREW as slices got finer: 9.5e-4 (spacing 0.5), 1.4e-4 (0.05), 6.1e-4 (0.01, ~3400
  // slices), 3.1e-3 (0.0025): 1 - exp cancels in float32 when sigma * h ~ 1e-5. The two
  // accumulation orders agree to 2.3e-6 at 0.01, so the order is not the cause. With
  // -expm1() (kernels/slice.cl at every vector width; docs/accuracy.md) it converges:
  // 9.5e-4, 9.8e-5, 1.6e-5. Bounds: 3e-4 at 0.05; at 0.01 at most 6e-5 and half the error
  // at 0.05 (1 - exp measures 6.1e-4, 4.4 times the error at 0.05); the orders within 1e-5.
  const Volume volume = stability_blobs(24);
  Scene s = light_angle_scene(volume, 180, 40);
  set_near_transparent_tf(s, 0.002);
  s.light.ambient = 1.0;  // light-independent: both slice orders give the same image
  const Image ref = reference(s, volume, 0.05, 0.05);
  Scene back = s;
  back.light.direction = -s.light.direction;  // the same planes, processed back to front
  double at_005 = 0;
  for (double spacing : {0.5, 0.05, 0.01}) {
    const Image ftb = slicing(s, volume, spacing, 32), btf = slicing(back, volume, spacing, 32);
    REQUIRE(all_finite(ftb));
    const double ef = relative_rms(ftb, ref), eb = relative_rms(btf, ref), between = relative_rms(ftb, btf);
    WARN("near-transparent, spacing " << spacing << ": relative rms error front to back " << ef
                                      << ", back to front " << eb << ", between them " << between);
    if (spacing == 0.05) CHECK(ef <= 3e-4);
    if (spacing == 0.05) at_005 = ef;
    if (spacing == 0.01) CHECK(ef <= 6e-5);
    if (spacing == 0.01) CHECK(ef <= 0.5 * at_005);
    CHECK(between <= 1e-5);
  }
}

TEST_CASE("stability: the light-volume ray caster with a near-transparent TF and fine steps",
          "[device][stability-cases][lightvolume]") {
  // The same near-transparent case for --method lightvolume (kernels/lightvolume.cl).
  // Ambient 1, so the light volume's resolution cannot matter. Relative RMS error at step
  // 0.05 / 0.01: 5.3e-7 / 2.4e-6 with -expm1(-sigma h) and the opacity summed on its own;
  // 9.8e-5 / 6.1e-4 with 1 - exp(-sigma h); 1.2e-4 / 7.1e-4 with -expm1 but T *= 1 - alpha
  // (the kernel before this test: its error grew as steps got finer). Bounds: 1e-5 and
  // 2e-5, each 4-20x above the measurement and 10x below either float cancellation.
  const Volume volume = stability_blobs(24);
  Scene s = light_angle_scene(volume, 180, 40);
  set_near_transparent_tf(s, 0.002);
  s.light.ambient = 1.0;
  const Image ref = reference(s, volume, 0.05, 0.05);
  RenderOptions o;
  o.method = Method::LightVolume;
  o.light_volume_resolution = 16;
  double error[2];
  const double steps[2] = {0.05, 0.01};
  for (int i = 0; i < 2; ++i) {
    s.quality.slice_spacing = steps[i];
    error[i] = relative_rms(render(s, volume, o).image, ref);
    WARN("lightvolume near-transparent, step " << steps[i] << ": relative rms error " << error[i]);
  }
  CHECK(error[0] <= 1e-5);
  CHECK(error[1] <= 2e-5);
}

TEST_CASE("stability: a narrow TF spike aliases until the spacing resolves it", "[device][stability-cases]") {
  // A spike of TF width 0.02 on a radial field: a shell 0.32 voxel thick. Unlit (ambient
  // 1), so only the eye sampling aliases; 40 px. Measured relative RMS error: 0.64
  // (spacing 1), 0.35 (0.5), 0.14 (0.25), 0.019 (0.125). Above the shell thickness the
  // samples step over the shell and the error falls 1.8-2.6x per halving; crossing it
  // (0.25 -> 0.125, eye samples 0.29 -> 0.14 voxel apart) it falls 7x. Asserted: aliased
  // at 1 voxel (> 0.3), a fall of at least 4x across the shell, and 0.04 at 0.125.
  const Volume volume = radial_volume(32);
  Scene s = light_angle_scene(volume, 120, 40);
  set_spike_tf(s, 0.5, 0.02, 0.5);
  s.light.ambient = 1.0;
  const Image ref = reference(s, volume, 0.005, 0.005);
  double e[4];
  const double spacings[4] = {1.0, 0.5, 0.25, 0.125};
  for (int i = 0; i < 4; ++i) {
    e[i] = relative_rms(slicing(s, volume, spacings[i], 64), ref);
    WARN("spike, spacing " << spacings[i] << ": relative rms error " << e[i]);
  }
  CHECK(e[0] > 0.3);
  CHECK(e[2] >= 4.0 * e[3]);
  CHECK(e[3] <= 0.04);
}

TEST_CASE("stability: 16x1x1 thin bricks and empty bricks render the single-brick image",
          "[device][stability-cases]") {
  // Bricks 2 voxels thick (16 along x of 32), and the same with the middle x in [10, 22)
  // zeroed so that bricks there are skipped while light crosses them. SPEC 6 asks 1e-4;
  // measured at most 1.8e-7 (float rounding of the brick-local arithmetic).
  Volume full = make_procedural("blobs", {32, 20, 16});
  full.min_max(full.range_lo, full.range_hi);
  const Volume gap = zero_x_range(full, 10, 22);
  const std::vector<ViewLight> all = view_light_cases();
  for (int empty = 0; empty < 2; ++empty) {
    const Volume& volume = empty ? gap : full;
    for (const ViewLight& vl : {all[1], all[2], all[4], all[8]}) {
      Scene s = make_case_scene(volume, vl, 40, 36);
      s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.05, 1, 1, 1, 0.0}, {1.0, 1, 0.8, 0.5, 0.3}};
      s.quality.early_termination = false;
      s.quality.slice_spacing = 0.5;
      s.quality.light_resolution = 64;
      RenderOptions o;
      o.distributed.calibrate = false;
      const Image one = render(s, volume, o).image;
      s.distribution.bricks = {16, 1, 1};
      const RenderResult split = render(s, volume, o);
      INFO(vl.name << (empty ? ", empty middle" : ""));
      CHECK(image_difference(one, split.image).max_abs <= 1e-4);
      if (empty) CHECK(split.stats["bricks_skipped"].get<int>() > 0);
    }
  }
}

TEST_CASE("stability: a perspective eye close to the volume and inside it", "[device][stability-cases]") {
  // SPEC 3 counts only t >= 0 on each ray and puts no limit on where the eye is; the
  // slicer takes samples only where t >= 0 and composites each ray "under" or "over" by
  // the sign of its own direction along the slice normal, so an eye inside works. fov
  // 90 deg, 40 px, light 128. Measured RMS error at spacing 1 / 0.5 / 0.25: eye 0.3
  // diagonals out 9.6e-4 / 4.5e-4 / 1.8e-4; eye inside 9.8e-3 / 2.7e-3 / 8.2e-4.
  // Bounds: 2x the error at 0.25 and a fall of at least 3x from 1 to 0.25 (measured 5.3x
  // and 12x).
  const Volume volume = stability_blobs(24);
  for (int inside = 0; inside < 2; ++inside) {
    Scene s = make_case_scene(volume, view_light_cases()[8], 40, 40);
    if (inside) make_inside_eye(s, glm::dvec3(1.0, -1.5, 0.5), 90);
    else make_close_eye(s, volume, 0.3, 90);
    const Image ref = reference(s, volume, 0.125, 0.125);
    double e[3];
    const double spacings[3] = {1.0, 0.5, 0.25};
    for (int i = 0; i < 3; ++i) {
      const Image img = slicing(s, volume, spacings[i], 128);
      REQUIRE(all_finite(img));
      e[i] = image_difference(img, ref).rms;
      WARN((inside ? "inside" : "close") << ", spacing " << spacings[i] << ": rms error " << e[i]);
    }
    CHECK(e[2] <= (inside ? 1.6e-3 : 3.6e-4));
    CHECK(e[0] >= 3.0 * e[2]);
  }
}
