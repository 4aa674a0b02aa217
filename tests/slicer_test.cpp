// Device tests of the half-angle slicer against closed forms and against the reference
// integrator (SPEC §2): convergence as slices get finer and the light buffer sharper.
#include <catch2/catch.hpp>

#include <cmath>

#include "tests/test_scenes.h"
#include "tests/test_volumes.h"

using namespace dtvr;
using namespace dtvr::testing;

namespace {

Volume constant_volume(int n, float value) {
  Volume v;
  v.dims = {n, n, n};
  v.type = VoxelType::Float32;
  v.bytes.resize(v.voxel_count() * 4);
  for (size_t i = 0; i < v.voxel_count(); ++i) std::memcpy(&v.bytes[i * 4], &value, 4);
  v.range_lo = 0;
  v.range_hi = 1;
  return v;
}

// The homogeneous box, orthographic view along +y, light from +z (SPEC §2 in closed form).
struct BoxCase {
  Volume volume = constant_volume(16, 1.0f);
  Scene scene;
  double sigma = 0;
  glm::dvec3 rgb{1.0, 0.5, 0.25};
  BoxCase(double ambient, double a) {
    scene = make_scene(volume, {0, 1, 0}, {0, 0, 1}, 32, 32);
    scene.camera.up = {0, 0, 1};
    scene.camera.eye = {0, -50, 0};
    scene.camera.height = 24;
    scene.transfer_function.points = {{0, rgb.r, rgb.g, rgb.b, a}, {1, rgb.r, rgb.g, rgb.b, a}};
    scene.transfer_function.reference_distance = 1;
    scene.light.ambient = ambient;
    sigma = -std::log(1 - a);
  }
  // Pixel (x, y) of the analytic image, or 0 outside the box.
  glm::dvec4 analytic(int x, int y) const {
    const double wx = ((x + 0.5) / 32 * 2 - 1) * 12, wz = (1 - (y + 0.5) / 32 * 2) * 12;
    if (std::abs(wx) > 8 || std::abs(wz) > 8) return glm::dvec4(0);
    const double a = 1 - std::exp(-sigma * 16);
    const double t = std::exp(-sigma * (8 - wz));
    const double e = scene.light.ambient + (1 - scene.light.ambient) * t;
    return glm::dvec4(rgb * e * a, a);
  }
};

double max_error_vs_analytic(const BoxCase& c, const Image& img) {
  double worst = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const glm::dvec4 want = c.analytic(x, y);
      for (int ch = 0; ch < 4; ++ch) worst = std::max(worst, std::abs(img.pixel(x, y)[ch] - want[ch]));
    }
  return worst;
}

}  // namespace

TEST_CASE("slicer: homogeneous box matches the closed form and converges", "[device][closed-form]") {
  BoxCase c(0.0, 0.1);
  const double coarse = max_error_vs_analytic(c, render_slicing(c.scene, c.volume, 0.5, 64));
  const double fine = max_error_vs_analytic(c, render_slicing(c.scene, c.volume, 0.125, 256));
  WARN("homogeneous box max error: spacing 0.5 / light 64: " << coarse << ", 0.125 / 256: " << fine);
  CHECK(fine < 0.01);
  CHECK(fine < 0.5 * coarse);
}

TEST_CASE("slicer: ambient 1 gives no shadow", "[device][closed-form]") {
  BoxCase c(1.0, 0.1);
  const Image img = render_slicing(c.scene, c.volume, 0.25, 64);
  const double err = max_error_vs_analytic(c, img);
  WARN("ambient 1 max error " << err);
  CHECK(err < 0.01);
  // Near the box's bottom face the ambient-0 image is deep in shadow; ambient 1 is not.
  BoxCase dark(0.0, 0.1);
  const Image shadowed = render_slicing(dark.scene, dark.volume, 0.25, 64);
  CHECK(img.pixel(16, 25)[0] > 3 * shadowed.pixel(16, 25)[0]);  // exp(-0.105 * 15.1) = 0.2
}

TEST_CASE("slicer: a zero-opacity transfer function gives an empty image", "[device][closed-form]") {
  BoxCase c(0.0, 0.0);
  const Image img = render_slicing(c.scene, c.volume, 0.5, 64);
  for (float v : img.rgba) REQUIRE(v == 0.0f);
}

TEST_CASE("slicer: converges to the reference integral in every view/light configuration",
          "[device][convergence]") {
  const Volume volume = blob_volume(20);
  ReferenceOptions ro;
  ro.eye_step = 0.1;
  ro.light_step = 0.1;
  for (const ViewLight& vl : view_light_cases()) {
    SECTION(vl.name) {
      const Scene scene = make_case_scene(volume, vl, 40, 40);
      const Image ref = render_reference(scene, volume, ro);
      const double e1 = image_difference(render_slicing(scene, volume, 1.0, 32), ref).rms;
      const double e2 = image_difference(render_slicing(scene, volume, 0.5, 64), ref).rms;
      const double e3 = image_difference(render_slicing(scene, volume, 0.25, 128), ref).rms;
      WARN(vl.name << ": RMS error at spacing 1/0.5/0.25, light 32/64/128: " << e1 << " " << e2 << " " << e3);
      // Measured: ratios 0.35-0.5, e3 1.3e-4 to 2.8e-4 (reference error ~1e-5).
      CHECK(e2 < 0.7 * e1);
      CHECK(e3 < 0.7 * e2);
      CHECK(e3 < 6e-4);
    }
  }
}

// kernels/slice.cl built for one lane (VW = 1, what GPUs run) and for 4, 8 and 16
// explicit-vector lanes (what CPU devices run) computes the same samples.
TEST_CASE("slicer: every vector width renders the same image", "[device]") {
  const Volume volume = blob_volume(20);
  for (const ViewLight& vl : view_light_cases()) {
    Scene s = make_case_scene(volume, vl, 37, 29);  // widths that end rows mid-vector
    s.distribution.bricks = {2, 1, 2};
    s.quality.early_termination = true;
    RenderOptions o;
    o.distributed.brick.count_samples = true;
    const std::array<Image, 4> images = render_every_width(s, volume, o);
    INFO(vl.name);
    for (int i = 1; i < 4; ++i) CHECK(image_difference(images[0], images[i]).max_abs <= 1e-5);
  }
}

// Empty-space skipping leaves out only samples of opacity 0: same image, less work.
TEST_CASE("slicer: empty-space skipping gives the same image with fewer samples", "[device]") {
  // A small ball in one corner of an otherwise empty volume.
  Volume volume = dtvr::testing::float_volume({40, 36, 32}, glm::dvec3(1.0), [](int i, int j, int k) {
    const double r2 = (i - 10.0) * (i - 10.0) + (j - 9.0) * (j - 9.0) + (k - 8.0) * (k - 8.0);
    return std::exp(-r2 / 30.0);
  });
  for (const ViewLight& vl : view_light_cases()) {
    Scene s = make_case_scene(volume, vl, 40, 40);
    s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.3, 1, 1, 1, 0.0}, {1.0, 1, 0.7, 0.4, 0.2}};
    for (const glm::ivec3 split : {glm::ivec3(1, 1, 1), glm::ivec3(2, 2, 1)}) {
      s.distribution.bricks = split;
      RenderOptions on, off;
      on.distributed.brick.count_samples = off.distributed.brick.count_samples = true;
      off.distributed.brick.skip_empty = false;
      const RenderResult a = render(s, volume, on), b = render(s, volume, off);
      INFO(vl.name << ", " << split.x << "x" << split.y << "x" << split.z);
      CHECK(image_difference(a.image, b.image).max_abs <= 1e-6);
      CHECK(a.stats["render_pass"]["eye_work_items"].get<double>() <
            0.9 * b.stats["render_pass"]["eye_work_items"].get<double>());
    }
  }
}

// 16-bit buffers (BrickRendererOptions::half_buffers): every kernel path stores halves,
// so the image moves by about the half rounding of the accumulators (2^-11 relative per
// store, accumulated over the slices), not more, and the error against the integral
// stays near float32's at the default spacing.
TEST_CASE("slicer: half-precision buffers stay within their rounding of float32", "[device][precision]") {
  const Volume volume = blob_volume(20);
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = 0.1;
  for (const ViewLight& vl : view_light_cases()) {
    Scene s = make_case_scene(volume, vl, 37, 29);
    s.distribution.bricks = {2, 1, 1};  // shadow maps and their multiply into half buffers
    const Image ref = render_reference(s, volume, ro);
    for (int width : {1, 16}) {
      RenderOptions full, half;
      full.distributed.brick.vector_width = half.distributed.brick.vector_width = width;
      full.distributed.calibrate = half.distributed.calibrate = false;
      half.distributed.brick.half_buffers = true;
      const Image a = render(s, volume, full).image, b = render(s, volume, half).image;
      const double change = image_difference(a, b).max_abs;
      INFO(vl.name << ", vector width " << width << ": half vs float32 max " << change);
      CHECK(change > 0.0);   // it really stores halves
      CHECK(change <= 5e-3);  // measured up to ~1e-3
      CHECK(image_difference(b, ref).rms <= 1.5 * image_difference(a, ref).rms + 5e-4);
    }
  }
}

// Skipping decides visibility from the TF, the kernels read its table: a value just
// below the TF's support shares a table cell with one inside it and gets a little
// opacity from the interpolation. Skipping must hide only what the table hides.
TEST_CASE("slicer: skipping is exact for what the coarse TF table interpolates", "[device]") {
  // Half the volume at 0.29, where the TF is exactly 0, in the table cell [2/7, 3/7] of
  // an 8-entry table whose upper entry is not 0; the other half empty.
  Volume volume = dtvr::testing::float_volume({32, 32, 32}, glm::dvec3(1.0), [](int i, int, int) {
    return i < 16 ? 0.29 : 0.0;
  });
  const ViewLight vl = view_light_cases()[1];
  Scene s = make_case_scene(volume, vl, 32, 32);
  s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.3, 1, 1, 1, 0.0}, {1.0, 1, 1, 1, 0.8}};
  s.quality.tf_table_size = 8;
  RenderOptions on, off;
  off.distributed.brick.skip_empty = false;
  const Image a = render(s, volume, on).image, b = render(s, volume, off).image;
  double alpha = 0;
  for (size_t i = 3; i < b.rgba.size(); i += 4) alpha = std::max(alpha, double(b.rgba[i]));
  CHECK(alpha > 1e-3);  // the table does show the slab
  CHECK(image_difference(a, b).max_abs <= 1e-6);
}
