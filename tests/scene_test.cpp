// Tests of the scene reader (SPEC §4): every key read with its value, defaults for
// optional keys, and bad input rejected with a message that starts with the key's path.
#include "host/core/scene.h"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "host/core/error.h"
#include "host/io/scene_file.h"
#include "tests/temp_dir.h"

using dtvr::Scene;
using nlohmann::json;

namespace {

// A scene that sets every key to a value other than its default.
json full_scene() {
  return json::parse(R"({
    "volume": { "file": "data/head.raw", "dims": [64, 32, 16], "type": "int16",
                "endian": "big", "spacing": [0.5, 0.75, 2], "range": [-100, 900] },
    "transfer_function": { "points": [[0.0, 0, 0, 0, 0], [0.4, 1, 0.8, 0.6, 0.05],
                                      [0.4, 2, 1, 1, 0.1], [1.0, 1, 1, 1, 0.3]],
                           "reference_distance": 1.5 },
    "camera": { "projection": "perspective", "eye": [0, -600, 10], "target": [1, 2, 3],
                "up": [0, 1, 1], "fov_y_deg": 40 },
    "light": { "direction": [0, 3, 4], "color": [0.5, 1, 2], "ambient": 0.25 },
    "image": { "width": 320, "height": 200, "background": [0.1, 0.2, 0.3, 0.5] },
    "quality": { "slice_spacing": 0.25, "light_resolution": 256,
                 "early_termination": false, "tf_table_size": 1024, "light_midpoint": false,
                 "preintegrated": true },
    "distribution": { "bricks": [2, 3, 1] }
  })");
}

// The smallest valid scene: only required keys.
json minimal_scene() {
  return json::parse(R"({
    "volume": { "procedural": "sphere", "dims": [8, 8, 8] },
    "transfer_function": { "points": [[0, 1, 1, 1, 0.5]] },
    "camera": { "projection": "orthographic", "eye": [0, -10, 0], "target": [0, 0, 0],
                "height": 20 },
    "light": { "direction": [0, 0, 2] },
    "image": { "width": 16, "height": 8 }
  })");
}

std::string parse_error(const json& j) {
  try {
    dtvr::parse_scene(j, "/base");
  } catch (const dtvr::Error& e) {
    return e.what();
  }
  return "(no error)";
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

using dtvr::testing::TempDir;

}  // namespace

TEST_CASE("parse_scene reads every key of a full scene", "[scene]") {
  const Scene s = dtvr::parse_scene(full_scene(), "/scenes");
  CHECK(s.volume.file == "/scenes/data/head.raw");
  CHECK(s.volume.procedural.empty());
  REQUIRE(s.volume.dims);
  CHECK(*s.volume.dims == glm::ivec3(64, 32, 16));
  REQUIRE(s.volume.type);
  CHECK(*s.volume.type == dtvr::VoxelType::Int16);
  CHECK(s.volume.big_endian);
  REQUIRE(s.volume.spacing);
  CHECK(*s.volume.spacing == glm::dvec3(0.5, 0.75, 2));
  REQUIRE(s.volume.range);
  CHECK(*s.volume.range == glm::dvec2(-100, 900));

  REQUIRE(s.transfer_function.points.size() == 4);
  CHECK(s.transfer_function.points[1] == std::array<double, 5>{0.4, 1, 0.8, 0.6, 0.05});
  CHECK(s.transfer_function.points[2] == std::array<double, 5>{0.4, 2, 1, 1, 0.1});
  CHECK(s.transfer_function.reference_distance == 1.5);
  CHECK(s.reference_distance_given);

  CHECK(s.camera.projection == dtvr::Projection::Perspective);
  CHECK(s.camera.eye == glm::dvec3(0, -600, 10));
  CHECK(s.camera.target == glm::dvec3(1, 2, 3));
  CHECK(s.camera.up == glm::dvec3(0, 1, 1));
  CHECK(s.camera.fov_y_deg == 40);

  CHECK(s.light.direction.x == Approx(0.0).margin(1e-15));
  CHECK(s.light.direction.y == Approx(0.6));
  CHECK(s.light.direction.z == Approx(0.8));
  CHECK(s.light.color == glm::dvec3(0.5, 1, 2));
  CHECK(s.light.ambient == 0.25);

  CHECK(s.image.width == 320);
  CHECK(s.image.height == 200);
  CHECK(s.image.background == glm::dvec4(0.1, 0.2, 0.3, 0.5));

  CHECK(s.quality.slice_spacing == 0.25);
  CHECK(s.quality.light_resolution == 256);
  CHECK_FALSE(s.quality.early_termination);
  CHECK(s.quality.tf_table_size == 1024);
  CHECK_FALSE(s.quality.light_midpoint);
  CHECK(s.quality.preintegrated);
  CHECK(s.distribution.bricks == glm::ivec3(2, 3, 1));
}

TEST_CASE("parse_scene applies defaults for optional keys", "[scene]") {
  const Scene s = dtvr::parse_scene(minimal_scene(), "/base");
  CHECK(s.volume.procedural == "sphere");
  CHECK(s.volume.file.empty());
  CHECK_FALSE(s.volume.type);
  CHECK_FALSE(s.volume.spacing);
  CHECK_FALSE(s.volume.range);
  CHECK_FALSE(s.volume.big_endian);
  CHECK_FALSE(s.reference_distance_given);
  CHECK(s.camera.projection == dtvr::Projection::Orthographic);
  CHECK(s.camera.height == 20);
  CHECK(s.camera.up == glm::dvec3(0, 0, 1));
  CHECK(s.light.direction == glm::dvec3(0, 0, 1));  // normalised from [0, 0, 2]
  CHECK(s.light.color == glm::dvec3(1, 1, 1));
  CHECK(s.light.ambient == 0.0);
  CHECK(s.image.background == glm::dvec4(0, 0, 0, 1));
  CHECK(s.quality.slice_spacing <= 0.0);  // auto
  CHECK(s.quality.light_resolution == 512);
  CHECK(s.quality.early_termination);
  CHECK(s.quality.tf_table_size == 4096);
  CHECK(s.quality.light_midpoint);
  CHECK_FALSE(s.quality.preintegrated);
  CHECK(s.quality.error_target == 0.0);
  CHECK_FALSE(s.quality.light_resolution_given);
  CHECK(s.distribution.bricks == glm::ivec3(1, 1, 1));
}

TEST_CASE("parse_scene tells an omitted split from one that names a single brick", "[scene]") {
  CHECK_FALSE(dtvr::parse_scene(minimal_scene(), "/base").distribution.given);
  json j = minimal_scene();
  j["distribution"] = json::object();
  CHECK_FALSE(dtvr::parse_scene(j, "/base").distribution.given);
  j["distribution"] = {{"bricks", {1, 1, 1}}};
  const Scene s = dtvr::parse_scene(j, "/base");
  CHECK(s.distribution.given);
  CHECK(s.distribution.bricks == glm::ivec3(1, 1, 1));
}

TEST_CASE("parse_scene normalises the light direction", "[scene]") {
  json j = minimal_scene();
  j["light"]["direction"] = {1, -2, 2};
  const Scene s = dtvr::parse_scene(j, "");
  CHECK(glm::length(s.light.direction) == Approx(1.0));
  CHECK(s.light.direction.x == Approx(1.0 / 3));
  CHECK(s.light.direction.y == Approx(-2.0 / 3));
  CHECK(s.light.direction.z == Approx(2.0 / 3));
}

TEST_CASE("parse_scene reads \"auto\" slice spacing and integral floats", "[scene]") {
  json j = full_scene();
  j["quality"]["slice_spacing"] = "auto";
  j["image"]["width"] = 64.0;  // an integral float is an integer
  const Scene s = dtvr::parse_scene(j, "");
  CHECK(s.quality.slice_spacing == 0.0);
  CHECK(s.image.width == 64);
}

TEST_CASE("parse_scene rejects bad input naming the key", "[scene]") {
  // Each case edits a valid scene and names the path its message must start with.
  const std::vector<std::pair<std::function<void(json&)>, std::string>> cases = {
      {[](json& j) { j["camera"]["fovy"] = 30; }, "camera.fovy: unknown key"},
      {[](json& j) { j["extra"] = 1; }, "extra: unknown key"},
      {[](json& j) { j["quality"]["bogus"] = true; }, "quality.bogus: unknown key"},
      {[](json& j) { j.erase("camera"); }, "camera:"},
      {[](json& j) { j["camera"].erase("eye"); }, "camera.eye:"},
      {[](json& j) { j["camera"]["fov_y_deg"] = "wide"; },
       "camera.fov_y_deg: expected a number in (0, 180)"},
      {[](json& j) { j["camera"]["fov_y_deg"] = 180; },
       "camera.fov_y_deg: expected a number in (0, 180)"},
      {[](json& j) { j["camera"]["fov_y_deg"] = 0; }, "camera.fov_y_deg:"},
      {[](json& j) { j["camera"]["projection"] = "fisheye"; }, "camera.projection:"},
      {[](json& j) {
         j["camera"]["up"] = {2, 1204, -14};
       },
       "camera.up: parallel to the view direction"},
      {[](json& j) {
         j["camera"]["target"] = {0, -600, 10};
       },
       "camera.target:"},
      {[](json& j) {
         j["camera"]["eye"] = {0, 1};
       },
       "camera.eye:"},
      {[](json& j) { j["camera"]["eye"][2] = true; }, "camera.eye[2]:"},
      {[](json& j) { j["camera"]["height"] = 5; }, "camera.height:"},
      {[](json& j) {
         j["light"]["direction"] = {0, 0, 0};
       },
       "light.direction: must be non-zero"},
      {[](json& j) {
         j["light"]["color"] = {1, -0.5, 1};
       },
       "light.color[1]:"},
      {[](json& j) { j["light"]["ambient"] = 1.5; }, "light.ambient:"},
      {[](json& j) { j["volume"]["procedural"] = "sphere"; }, "volume:"},
      {[](json& j) { j["volume"].erase("file"); }, "volume:"},
      {[](json& j) { j["volume"]["file"] = 3; }, "volume.file:"},
      {[](json& j) {
         j["volume"]["dims"] = {64, 0, 16};
       },
       "volume.dims[1]:"},
      {[](json& j) { j["volume"]["type"] = "int32"; }, "volume.type:"},
      {[](json& j) { j["volume"]["endian"] = "middle"; }, "volume.endian:"},
      {[](json& j) {
         j["volume"]["spacing"] = {1, 0, 1};
       },
       "volume.spacing[1]:"},
      {[](json& j) {
         j["volume"]["range"] = {5, 1};
       },
       "volume.range:"},
      {[](json& j) {
         j["transfer_function"]["points"][1] = {0.4, 1, 0.8, 0.6};
       },
       "transfer_function.points[1]:"},
      {[](json& j) { j["transfer_function"]["points"][2][0] = 0.3; },
       "transfer_function.points[2]: x must be non-decreasing"},
      {[](json& j) { j["transfer_function"]["points"][3][4] = 1.2; },
       "transfer_function.points[3][4]:"},
      {[](json& j) { j["transfer_function"]["points"][1][2] = -0.1; },
       "transfer_function.points[1][2]:"},
      {[](json& j) { j["transfer_function"]["points"][0][0] = -0.1; },
       "transfer_function.points[0][0]:"},
      {[](json& j) { j["transfer_function"]["points"] = json::array(); },
       "transfer_function.points:"},
      {[](json& j) { j["transfer_function"]["reference_distance"] = 0; },
       "transfer_function.reference_distance:"},
      {[](json& j) { j["image"]["width"] = 2.5; }, "image.width:"},
      {[](json& j) { j["image"]["height"] = 16385; }, "image.height:"},
      {[](json& j) { j["image"]["width"] = true; }, "image.width:"},
      {[](json& j) {
         j["image"]["background"] = {0, 0, 0};
       },
       "image.background:"},
      {[](json& j) { j["quality"]["slice_spacing"] = -1; }, "quality.slice_spacing:"},
      {[](json& j) { j["quality"]["slice_spacing"] = "fast"; }, "quality.slice_spacing:"},
      {[](json& j) { j["quality"]["light_resolution"] = 1; }, "quality.light_resolution:"},
      {[](json& j) { j["quality"]["early_termination"] = 1; }, "quality.early_termination:"},
      {[](json& j) { j["quality"]["tf_table_size"] = "4096"; }, "quality.tf_table_size:"},
      {[](json& j) { j["quality"]["light_midpoint"] = 1; }, "quality.light_midpoint:"},
      {[](json& j) { j["quality"]["preintegrated"] = "on"; }, "quality.preintegrated:"},
      {[](json& j) { j["quality"]["sub_samples"] = 0; }, "quality.sub_samples:"},
      {[](json& j) { j["quality"]["sub_samples"] = 2.5; }, "quality.sub_samples:"},
      {[](json& j) { j["quality"]["error_target"] = 0; }, "quality.error_target:"},
      {[](json& j) { j["quality"]["error_target"] = 1.5; }, "quality.error_target:"},
      {[](json& j) { j["quality"]["error_target"] = "1e-3"; }, "quality.error_target:"},
      {[](json& j) {
         j["distribution"]["bricks"] = {2, 0, 1};
       },
       "distribution.bricks[1]:"},
      {[](json& j) {
         j["distribution"]["bricks"] = {2, 2};
       },
       "distribution.bricks:"},
      {[](json& j) { j["distribution"] = 4; }, "distribution:"},
  };
  for (const auto& [edit, prefix] : cases) {
    json j = full_scene();
    edit(j);
    const std::string message = parse_error(j);
    INFO(j.dump());
    INFO("message: " << message);
    CHECK(starts_with(message, prefix));
    CHECK(message.find('\n') == std::string::npos);
  }
}

TEST_CASE("parse_scene checks procedural volumes", "[scene]") {
  json j = minimal_scene();
  j["volume"]["procedural"] = "teapot";
  CHECK(starts_with(parse_error(j), "volume.procedural:"));
  j = minimal_scene();
  j["volume"].erase("dims");
  CHECK(starts_with(parse_error(j), "volume.dims:"));
  j = minimal_scene();
  j["camera"]["fov_y_deg"] = 30;  // orthographic takes height, not a field of view
  CHECK(starts_with(parse_error(j), "camera.fov_y_deg:"));
  j = minimal_scene();
  j["camera"].erase("height");
  CHECK(starts_with(parse_error(j), "camera.height:"));
}

// Found by fuzz_scene (docs/reliability.md): nlohmann::json reports a number too large
// for a double ("1e999") as out_of_range, not parse_error, and that escaped as an
// exception of the JSON library instead of the file's one-line error.
TEST_CASE("a scene file with a number too large for a double is invalid JSON", "[scene][fuzz]") {
  TempDir dir;
  const std::string huge = dir.write("huge.json", "{ \"camera\": { \"height\": 1e999 } }\n");
  CHECK_THROWS_WITH(dtvr::load_scene_file(huge), Catch::StartsWith(huge + ": invalid JSON: ") && !Catch::Contains("\n"));
}

TEST_CASE("load_scene_file reports unreadable and malformed files", "[scene]") {
  TempDir dir;
  const std::string missing = (dir.path / "missing.json").string();
  CHECK_THROWS_WITH(dtvr::load_scene_file(missing), missing + ": cannot read scene file");
  CHECK_THROWS_WITH(dtvr::load_scene_file(dir.path.string()),
                    dir.path.string() + ": cannot read scene file");

  const std::string bad = dir.write("bad.json", "{ \"volume\": { \"file\": \n");
  try {
    dtvr::load_scene_file(bad);
    FAIL("no error for malformed JSON");
  } catch (const dtvr::Error& e) {
    const std::string message = e.what();
    CHECK(starts_with(message, bad + ": invalid JSON: "));
    CHECK(message.find('\n') == std::string::npos);
  }
  // Validation errors keep the key path.
  json j = full_scene();
  j["light"]["ambient"] = -1;
  CHECK_THROWS_WITH(dtvr::load_scene_file(dir.write("range.json", j.dump())),
                    Catch::StartsWith("light.ambient:"));
}

TEST_CASE("load_scene_file resolves volume paths from the scene's folder", "[scene]") {
  TempDir dir;
  json j = full_scene();
  j["volume"]["file"] = "../volumes/head.raw";
  const std::string path = dir.write("scenes/s.json", j.dump());
  const Scene s = dtvr::load_scene_file(path);
  CHECK(std::filesystem::path(s.volume.file) == (dir.path / "volumes/head.raw").lexically_normal());

  j["volume"]["file"] = "/abs/head.raw";  // absolute paths are kept
  CHECK(dtvr::load_scene_file(dir.write("scenes/abs.json", j.dump())).volume.file ==
        "/abs/head.raw");
}

TEST_CASE("default_scene is the perspective head phantom at 512x512", "[scene]") {
  const Scene s = dtvr::default_scene();
  CHECK(s.volume.procedural == "head_phantom");
  REQUIRE(s.volume.dims);
  CHECK(*s.volume.dims == glm::ivec3(128));
  CHECK(s.camera.projection == dtvr::Projection::Perspective);
  CHECK(s.camera.fov_y_deg == 22);
  CHECK(s.image.width == 512);
  CHECK(s.image.height == 512);
  CHECK(glm::length(s.light.direction) == Approx(1.0));
  CHECK(s.light.ambient == 0.08);
  CHECK(s.quality.slice_spacing <= 0.0);
  CHECK(s.quality.preintegrated);  // the phantom's skin aliases without (docs/accuracy.md)
  // Air is transparent, brain (x 0.31) translucent, the inner features (x 0.41-0.47)
  // more opaque so they cast shadows into it, the skull (x 0.98) a faint shell.
  const auto& tf = s.transfer_function;
  CHECK(tf.evaluate(0.05).a == 0.0);
  CHECK(tf.evaluate(0.32).a > 0.0);
  CHECK(tf.evaluate(0.32).a < 0.02);
  CHECK(tf.evaluate(0.44).a > 3 * tf.evaluate(0.32).a);
  CHECK(tf.evaluate(0.98).a > 0.0);
}

TEST_CASE("resolve_scene fills volume-dependent defaults", "[scene]") {
  dtvr::Volume volume;
  volume.dims = glm::ivec3(4);
  volume.spacing = glm::dvec3(2.0, 0.8, 1.0);

  Scene s = dtvr::parse_scene(minimal_scene(), "");
  dtvr::resolve_scene(s, volume);
  CHECK(s.transfer_function.reference_distance == Approx(0.8));
  CHECK(s.quality.slice_spacing == Approx(0.4));

  // Values given in the scene are kept.
  Scene given = dtvr::parse_scene(full_scene(), "");
  dtvr::resolve_scene(given, volume);
  CHECK(given.transfer_function.reference_distance == 1.5);
  CHECK(given.quality.slice_spacing == 0.25);
}
