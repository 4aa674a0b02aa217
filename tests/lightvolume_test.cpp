// Device tests of the second method, `--method lightvolume` (host/lightvolume_renderer.h):
// ray casting with a light-aligned 3D transmittance volume, checked against closed forms
// of SPEC §2, against the reference integrator (convergence as the step and the light
// volume's texels shrink, orthographic and perspective, light from the front, side and
// back), against the slicer, and for its error cases.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "host/core/error.h"
#include "host/methods/lightvolume_renderer.h"
#include "comm/local_communicator.h"
#include "tests/test_scenes.h"
#include "tests/test_volumes.h"

using namespace dtvr;
using namespace dtvr::testing;

namespace {

RenderResult render_lightvolume_full(Scene s, const Volume& volume, double step, int resolution) {
  s.quality.slice_spacing = step;
  RenderOptions o;
  o.method = Method::LightVolume;
  o.light_volume_resolution = resolution;
  return render(s, volume, o);
}

Image render_lightvolume(const Scene& s, const Volume& volume, double step, int resolution) {
  return render_lightvolume_full(s, volume, step, resolution).image;
}

// 16^3 voxels of 1.0, constant TF of opacity `a` per voxel, orthographic view along +y of
// the whole box, light from +z: every eye ray runs at one depth below the lit face, so
//   A = 1 - exp(-16 sigma),  C = rgb * (ambient + (1 - ambient) exp(-sigma (8 - z))) * A.
struct HomogeneousBox {
  Volume volume = float_volume({16, 16, 16}, glm::dvec3(1.0), [](int, int, int) { return 1.0; });
  Scene scene;
  glm::dvec3 rgb{1.0, 0.5, 0.25};
  double sigma;
  HomogeneousBox(double ambient, double a) : sigma(-std::log(1.0 - a)) {
    scene = make_scene(volume, {0, 1, 0}, {0, 0, 1}, 32, 32);
    scene.camera.up = {0, 0, 1};
    scene.camera.eye = {0, -50, 0};
    scene.camera.height = 24;  // pixel centres at 0.75 (i + 0.5) - 12: never on a face
    scene.transfer_function.points = {{0, rgb.r, rgb.g, rgb.b, a}, {1, rgb.r, rgb.g, rgb.b, a}};
    scene.transfer_function.reference_distance = 1;
    scene.light.ambient = ambient;
  }
  double max_error(const Image& img) const {
    double worst = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const double wx = 0.75 * (x + 0.5) - 12, wz = 12 - 0.75 * (y + 0.5);
        glm::dvec4 want(0.0);
        if (std::abs(wx) < 8 && std::abs(wz) < 8) {
          const double A = 1 - std::exp(-sigma * 16);
          const double e = scene.light.ambient + (1 - scene.light.ambient) * std::exp(-sigma * (8 - wz));
          want = glm::dvec4(rgb * e * A, A);
        }
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(img.pixel(x, y)[c] - want[c]));
      }
    return worst;
  }
};

}  // namespace

TEST_CASE("lightvolume: --method lightvolume is parsed, bad names list it", "[lightvolume]") {
  CHECK(parse_method("lightvolume") == Method::LightVolume);
  try {
    parse_method("raycast");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("lightvolume") != std::string::npos);
  }
}

TEST_CASE("lightvolume: a zero-opacity transfer function gives an empty image", "[lightvolume][closed-form]") {
  HomogeneousBox c(0.0, 0.0);
  const Image img = render_lightvolume(c.scene, c.volume, 0.5, 32);
  REQUIRE(img.width == 32);
  for (float v : img.rgba) REQUIRE(v == 0.0f);
}

TEST_CASE("lightvolume: homogeneous box matches the closed form and converges", "[lightvolume][closed-form]") {
  HomogeneousBox c(0.0, 0.1);
  // The eye segments are exact in a constant medium; what is left is the linear
  // interpolation of exp(-sigma w) between depth nodes, O(dw^2).
  const double coarse = c.max_error(render_lightvolume(c.scene, c.volume, 1.0, 8));
  const double fine = c.max_error(render_lightvolume(c.scene, c.volume, 1.0, 64));
  WARN("lightvolume homogeneous box max error: light volume 8: " << coarse << ", 64: " << fine);
  CHECK(fine < 2e-4);
  CHECK(fine < 0.25 * coarse);
  // Ambient 1: no shadow at all, so nothing but float rounding is left.
  HomogeneousBox lit(1.0, 0.1);
  CHECK(lit.max_error(render_lightvolume(lit.scene, lit.volume, 0.7, 8)) < 1e-5);
}

TEST_CASE("lightvolume: converges to the reference integral for orthographic and perspective eyes and front side and back light",
          "[lightvolume][convergence]") {
  const Volume volume = blob_volume(20);
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = 0.1;
  for (const ViewLight& vl : view_light_cases()) {
    if (vl.name != "headlight" && vl.name != "side light 60deg" && vl.name != "backlit" &&
        vl.name != "perspective far" && vl.name != "perspective close")
      continue;
    SECTION(vl.name) {
      const Scene scene = make_case_scene(volume, vl, 32, 32);
      const Image ref = render_reference(scene, volume, ro);
      // Step 1 / 0.5 / 0.25 voxel with light texels of about 2 / 1 / 0.5 voxel.
      const double e1 = image_difference(render_lightvolume(scene, volume, 1.0, 16), ref).rms;
      const double e2 = image_difference(render_lightvolume(scene, volume, 0.5, 32), ref).rms;
      const double e3 = image_difference(render_lightvolume(scene, volume, 0.25, 64), ref).rms;
      WARN(vl.name << ": lightvolume RMS error at step 1/0.5/0.25, light volume 16/32/64: " << e1 << " " << e2
                   << " " << e3);
      CHECK(e2 < 0.6 * e1);
      CHECK(e3 < 0.6 * e2);
      CHECK(e3 < 2e-4);
    }
  }
}

// Both methods converge to the same integral: at fine settings they must agree within the
// sum of the error bounds their convergence tests assert (slicer 6e-4 at spacing 0.25 /
// light 128, tests/slicer_test.cpp; lightvolume 2e-4 at step 0.25 / 64, above).
TEST_CASE("lightvolume: agrees with the slicer", "[lightvolume]") {
  const Volume volume = blob_volume(20);
  for (const ViewLight& vl : view_light_cases()) {
    if (vl.name != "light at 89deg" && vl.name != "octant -x-y-z" && vl.name != "perspective close") continue;
    const Scene scene = make_case_scene(volume, vl, 32, 32);
    const Image a = render_lightvolume(scene, volume, 0.25, 64);
    const Image b = render_slicing(scene, volume, 0.25, 128);
    const ReferenceError d = image_difference(a, b);
    INFO(vl.name << ": RMS difference " << d.rms << ", max " << d.max_abs);
    CHECK(d.rms < 6e-4 + 2e-4);
  }
}

TEST_CASE("lightvolume: early termination stops within its thresholds and takes fewer samples", "[lightvolume]") {
  const Volume volume = blob_volume(20);
  Scene s = make_case_scene(volume, view_light_cases()[0], 32, 32);
  s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.2, 1, 0.8, 0.6, 0.9}, {1.0, 1, 1, 1, 0.95}};
  const RenderResult off = render_lightvolume_full(s, volume, 0.5, 32);
  s.quality.early_termination = true;
  const RenderResult on = render_lightvolume_full(s, volume, 0.5, 32);
  // The eye stops above opacity 0.999 (at most 0.001 of the colour is left out), light rays
  // below transmittance 0.001 (light that dim changes the colour by at most 0.001;
  // host/slicing/frame_setup.h).
  CHECK(image_difference(on.image, off.image).max_abs <= 0.002);
  CHECK(on.stats["eye_samples"].get<double>() < 0.9 * off.stats["eye_samples"].get<double>());
  CHECK(on.stats["light_samples"].get<double>() < 0.9 * off.stats["light_samples"].get<double>());
}

// kernels/lightvolume.cl with explicit-vector lanes (VW > 1, the CPU default) against one
// lane (VW = 1): same maths lane by lane, so the same image up to float rounding and the
// same sample counts. 37x29 pixels and 21 light texels end every row mid-vector; the
// opaque TF makes early termination stop eye and light lanes at different samples, so
// finished lanes must keep their results while others march on.
TEST_CASE("lightvolume: every vector width renders the same image", "[lightvolume][vector]") {
  const Volume volume = blob_volume(20);
  for (const ViewLight& vl : view_light_cases()) {
    if (vl.name != "side light 60deg" && vl.name != "perspective close") continue;
    Scene s = make_case_scene(volume, vl, 37, 29);
    s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.2, 1, 0.8, 0.6, 0.9}, {1.0, 1, 1, 1, 0.95}};
    s.quality.early_termination = true;
    s.quality.slice_spacing = 0.5;
    RenderOptions o;
    o.method = Method::LightVolume;
    o.light_volume_resolution = 21;
    auto run = [&](int vw) {
      o.distributed.brick.vector_width = vw;
      RenderResult r = render(s, volume, o);
      REQUIRE(r.stats["vector_width"] == vw);
      return r;
    };
    const RenderResult scalar = run(1);
    // The scene must exercise termination: some pixels opaque, some empty.
    int opaque = 0, empty = 0;
    for (int y = 0; y < 29; ++y)
      for (int x = 0; x < 37; ++x) {
        const float a = scalar.image.pixel(x, y)[3];
        opaque += a > 0.99f;
        empty += a == 0.0f;
      }
    REQUIRE(opaque > 20);
    REQUIRE(empty > 20);
    for (int vw : {4, 8, 16}) {
      const RenderResult v = run(vw);
      INFO(vl.name << ", vector width " << vw);
      CHECK(image_difference(v.image, scalar.image).max_abs < 1e-5);
      CHECK(v.stats["eye_samples"] == scalar.stats["eye_samples"]);
      CHECK(v.stats["light_samples"] == scalar.stats["light_samples"]);
    }
  }
}

TEST_CASE("lightvolume: stats report the light volume and device memory", "[lightvolume]") {
  const Volume volume = blob_volume(20);
  const Scene s = make_case_scene(volume, view_light_cases()[1], 24, 24);
  const RenderResult r = render_lightvolume_full(s, volume, 0.5, 20);
  const nlohmann::json& lv = r.stats["light_volume"];
  REQUIRE(r.stats["method"] == "lightvolume");
  CHECK(lv["resolution"][0] == 20);
  CHECK(lv["resolution"][1] == 20);
  const double bytes = 4.0 * 20 * 20 * lv["resolution"][2].get<double>();
  CHECK(lv["bytes"].get<double>() == bytes);
  CHECK(r.stats["device_bytes"].get<double>() > bytes + double(volume.bytes.size()));
  CHECK(r.stats["eye_samples"].get<double>() > 0);
  CHECK(r.stats["device_ms_light_sweep"].get<double>() > 0);
  // Auto resolution: texels of one voxel across the light's footprint.
  const LightVolumeGrid g = make_light_volume_grid(s, volume, 0);
  CHECK(std::max(g.light.du, g.light.dv) <= 1.0);
  CHECK(std::max(g.light.du, g.light.dv) > 0.9);
}

TEST_CASE("lightvolume: bad input gives a clear dtvr::Error", "[lightvolume]") {
  const Volume volume = blob_volume(20);
  const Scene s = make_case_scene(volume, view_light_cases()[0], 16, 16);
  // 16384^2 texels times ~16384 depth nodes: far beyond any device's largest allocation.
  try {
    render_lightvolume(s, volume, 0.5, 16384);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("exceeds the largest allocation") != std::string::npos);
  }
  CHECK_THROWS_AS(render_lightvolume(s, volume, 0.5, 1), Error);
  // Several ranks: refused (it renders in one process).
  auto group = make_local_group(2);
  RenderOptions o;
  o.method = Method::LightVolume;
  o.ranks = group[0].get();
  try {
    render(s, volume, o);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("one process") != std::string::npos);
  }
}

// The command line: `--method lightvolume` renders; a bad light volume resolution is one
// error line, a non-zero exit and no output file (SPEC §5).
TEST_CASE("lightvolume: dtvr render --method lightvolume", "[lightvolume][cli]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("dtvr_lightvolume_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string bin = DTVR_BINARY;
  auto run = [&](const std::string& args) {
    const std::string cmd = "cd '" + dir.string() + "' && '" + bin + "' render " + args + " >out.txt 2>err.txt";
    return std::system(cmd.c_str());
  };
  CHECK(run("--method lightvolume --size 24x24 --out lv.png --stats lv.json") == 0);
  CHECK(fs::exists(dir / "lv.png"));
  std::ifstream stats(dir / "lv.json");
  const nlohmann::json j = nlohmann::json::parse(stats);
  CHECK(j["method"] == "lightvolume");
  CHECK(run("--method lightvolume --size 24x24 --light-volume-resolution 1 --out bad.png") != 0);
  CHECK(!fs::exists(dir / "bad.png"));
  std::ifstream err(dir / "err.txt");
  std::string line, all;
  int lines = 0;
  while (std::getline(err, line)) ++lines, all += line;
  CHECK(lines == 1);
  CHECK(all.find("dtvr: error: --light-volume-resolution") == 0);
  fs::remove_all(dir);
}

// Translucency (SPEC §2b) on the light volume: its depth nodes lie on planes perpendicular
// to the light, so the sideways spread is taken at equal depth, and the method converges
// in every view/light configuration, also those where the slicer keeps half-angle planes
// with a bias (tests/scattering_slicer_test.cpp).
TEST_CASE("lightvolume with scattering: converges to the reference in every view/light configuration",
          "[lightvolume][convergence][scattering]") {
  const Volume volume = blob_volume(20);
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = 0.1;
  ro.scattering.step = 0.25;
  for (const ViewLight& vl : view_light_cases())
    SECTION(vl.name) {
      Scene scene = make_case_scene(volume, vl, 32, 32);
      turn_on_scattering(scene, 2.0);
      const Image ref = render_reference(scene, volume, ro);
      const double e1 = image_difference(render_lightvolume(scene, volume, 1.0, 16), ref).rms;
      const double e2 = image_difference(render_lightvolume(scene, volume, 0.5, 32), ref).rms;
      const double e3 = image_difference(render_lightvolume(scene, volume, 0.25, 64), ref).rms;
      WARN(vl.name << ", scattering: lightvolume RMS error at step 1/0.5/0.25, light volume 16/32/64: " << e1 << " "
                   << e2 << " " << e3);
      CHECK(e2 < 0.75 * e1);
      CHECK(e3 < 0.75 * e2);
      CHECK(e3 < 1e-3);
    }
}

TEST_CASE("lightvolume with scattering: every vector width renders the same image", "[lightvolume][scattering]") {
  const Volume volume = blob_volume(20);
  Scene s = make_case_scene(volume, view_light_cases()[5], 37, 29);
  turn_on_scattering(s, 2.0);
  RenderOptions o;
  o.method = Method::LightVolume;
  o.light_volume_resolution = 32;
  const std::array<Image, 4> images = render_every_width(s, volume, o);
  for (int i = 1; i < 4; ++i) CHECK(image_difference(images[0], images[i]).max_abs <= 1e-5);
  Scene off = s;
  off.light.scattering.albedo = 0.0;
  o.distributed.brick.vector_width = 16;
  CHECK(image_difference(render(off, volume, o).image, images[3]).max_abs > 1e-3);  // it does something
}
