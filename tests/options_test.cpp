// The option tables (host/cli/options.h, render_options.h) without running a binary:
// how arguments are split, the one-line errors (SPEC §5), what each declaration sets in
// the scene and the render options, and the --help lines; also that every render option
// documents itself.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "host/cli/options.h"
#include "host/cli/render_options.h"
#include "host/core/error.h"
#include "tests/error_of.h"

using namespace dtvr;

namespace {

const std::vector<OptionSpec>& test_specs() {
  static const std::vector<OptionSpec> specs = concat(
      {{"--out", "FILE", read::text(), "", "where to write"},
       {"--scene", "S.json", read::text(), "", "repeat for several"},
       {"--full", "", nullptr, "", "a flag"},
       {"--targets", "a,b", read::numbers_between(',', 0, 1), "", "errors to aim for"}},
      render_options());
  return specs;
}

OptionValues parse(const std::vector<std::string>& args, const std::string& pass_prefix = "") {
  return parse_options(test_specs(), args, "dtvr", pass_prefix);
}

std::string error_of(const std::vector<std::string>& args) {
  return dtvr::testing::error_of([&] { parse(args); });
}

}  // namespace

TEST_CASE("options: values as separate words or after '=', the last occurrence wins", "[options]") {
  const OptionValues o = parse({"--out", "a.png", "--size=64x32", "--out=b.exr", "--reference-step", "-1"});
  CHECK(o.get<std::string>("--out", "") == "b.exr");
  CHECK(o.get<std::vector<int>>("--size", {}) == std::vector<int>{64, 32});
  CHECK(o.get<double>("--reference-step", 0) == -1.0);  // a value may start with '-'
  CHECK(o.get<int>("--vector-width", 7) == 7);            // not given: the fallback
  CHECK_FALSE(o.has("--scene"));
}

TEST_CASE("options: a repeated option keeps every occurrence, a flag takes no value", "[options]") {
  const OptionValues o = parse({"--scene", "a.json", "--full", "--scene", "b.json"});
  CHECK(o.all<std::string>("--scene") == std::vector<std::string>{"a.json", "b.json"});
  CHECK(o.has("--full"));
  CHECK_FALSE(o.has("--out"));
}

TEST_CASE("options: the one-line errors name the option", "[options]") {
  CHECK(error_of({"--frobnicate", "1"}) == "--frobnicate: unknown option (see `dtvr --help`)");
  CHECK(error_of({"--frobnicate=1"}) == "--frobnicate: unknown option (see `dtvr --help`)");
  CHECK(error_of({"--size"}) == "--size: missing value");
  CHECK(error_of({"--out", "x", "--size="}) == "--size: missing value");
  CHECK(error_of({"--bricks", "2,x,1"}) == "--bricks: expected an integer in [1, 65536], got \"x\"");
  CHECK(error_of({"--bricks", "2,2"}) == "--bricks: expected 3 integers, got \"2,2\"");
  CHECK(error_of({"--size", "0x32"}) == "--size: expected an integer in [1, 16384], got \"0\"");
  CHECK(error_of({"--error-target", "2"}) == "--error-target: expected a number in (0, 1)");
  CHECK(error_of({"--slice-spacing", "0"}) == "--slice-spacing: expected a positive number or auto");
  CHECK(error_of({"--slice-spacing", "wide"}) == "--slice-spacing: expected a number, got \"wide\"");
  CHECK(error_of({"--skip-empty", "yes"}) == "--skip-empty: expected on or off, got \"yes\"");
  CHECK(error_of({"--buffer-precision", "f8"}) == "--buffer-precision: expected float32 or float16, got \"f8\"");
  CHECK(error_of({"--method", "bogus"}) == "--method: expected slicing, lightvolume or reference, got \"bogus\"");
  CHECK(error_of({"--targets", "0.1,1.5"}) == "--targets: expected numbers in (0, 1), got \"0.1,1.5\"");
  CHECK(error_of({"--out", "a", "stray"}) == "stray: unknown option (see `dtvr --help`)");
}

TEST_CASE("options: arguments with the pass-through prefix are kept, not refused", "[options]") {
  const OptionValues o = parse({"--benchmark_filter=slice", "--full"}, "--benchmark_");
  CHECK(o.passed() == std::vector<std::string>{"--benchmark_filter=slice"});
  CHECK(o.has("--full"));
}

TEST_CASE("options: the render options set the scene keys and render settings they name", "[options]") {
  const OptionValues o = parse({"--bricks", "2,1,3", "--slice-spacing", "auto", "--light-resolution", "300",
                                "--early-termination", "off", "--size", "40x30", "--method", "reference",
                                "--vector-width", "8", "--local-size", "32,4", "--buffer-precision", "float16",
                                "--device-memory-mb", "3", "--calibrate", "off", "--reference-step", "0.5"});
  Scene scene;
  scene.quality.slice_spacing = 1.0;
  o.override_scene(scene);
  CHECK(scene.distribution.bricks == glm::ivec3(2, 1, 3));
  CHECK(scene.quality.slice_spacing == 0.0);  // "auto"
  CHECK(scene.quality.light_resolution == 300);
  CHECK(scene.quality.light_resolution_given);
  CHECK_FALSE(scene.quality.early_termination);
  CHECK(scene.image.width == 40);
  CHECK(scene.image.height == 30);
  RenderOptions r;
  o.set_render_options(r);
  CHECK(r.method == Method::Reference);
  CHECK(r.distributed.brick.vector_width == 8);
  CHECK(r.distributed.brick.local_x == 32);
  CHECK(r.distributed.brick.local_y == 4);
  CHECK(r.distributed.brick.half_buffers);
  CHECK(r.distributed.device_memory_cap == size_t(3) << 20);
  CHECK_FALSE(r.distributed.calibrate);
  CHECK(r.reference_eye_step == 0.5);
  CHECK(r.reference_light_step == 0.5);
}

TEST_CASE("options: every render option sets something and documents itself", "[options]") {
  for (const OptionSpec& s : render_options()) {
    INFO(s.name);
    CHECK(bool(s.read));
    CHECK(bool(s.to_scene) != bool(s.to_options));  // one of the two, never both
    CHECK((s.to_scene ? !s.scene_key.empty() : !s.help.empty()));
    CHECK(format_options({s}).find(s.name) != std::string::npos);
  }
  CHECK_THROWS_AS(render_options({"--no-such-option"}), std::logic_error);
  CHECK(render_options({"--size", "--device"}).at(1).name == "--device");
}

TEST_CASE("options: --help lines put the help at column 33, continued lines under it", "[options]") {
  const std::string help = format_options(render_options({"--bricks", "--error-target", "--method"}));
  CHECK(help.find("    --bricks X,Y,Z               overrides distribution.bricks\n") == 0);
  CHECK(help.find("overrides quality.error_target: RMS error to aim for;\n"
                  "                                 picks auto") != std::string::npos);
  // A name too long for the column puts its help on the next line.
  CHECK(help.find("    --method slicing|lightvolume|reference\n"
                  "                                 half-angle slicing") != std::string::npos);
}
