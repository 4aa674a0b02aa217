// Tests of the scene written back as JSON (SPEC §7): parse_scene(scene_to_json(s)) is s
// in every field, through a text dump too; "choose for me" keys stay unchosen after
// resolve_scene; a merge patch is applied, validated, and rejected with parse_scene's line.
#include "host/io/scene_json.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "host/core/error.h"
#include "host/io/scene_file.h"

using dtvr::Scene;
using nlohmann::json;

namespace {

void check_same_volume(const dtvr::VolumeDesc& a, const dtvr::VolumeDesc& b) {
  CHECK(a.file == b.file);
  CHECK(a.procedural == b.procedural);
  CHECK(a.dataset == b.dataset);
  CHECK(a.dims == b.dims);
  CHECK(a.type == b.type);
  CHECK(a.big_endian == b.big_endian);
  CHECK(a.spacing == b.spacing);
  CHECK(a.range == b.range);
}

void check_same_view(const Scene& a, const Scene& b) {
  CHECK(a.transfer_function.points == b.transfer_function.points);
  CHECK(a.transfer_function.reference_distance == b.transfer_function.reference_distance);
  CHECK(a.reference_distance_given == b.reference_distance_given);
  CHECK(a.camera.projection == b.camera.projection);
  CHECK(a.camera.eye == b.camera.eye);
  CHECK(a.camera.target == b.camera.target);
  CHECK(a.camera.up == b.camera.up);
  CHECK(a.camera.fov_y_deg == b.camera.fov_y_deg);
  CHECK(a.camera.height == b.camera.height);
  CHECK(a.image.width == b.image.width);
  CHECK(a.image.height == b.image.height);
  CHECK(a.image.background == b.image.background);
  CHECK(a.distribution.bricks == b.distribution.bricks);
}

void check_same_light(const dtvr::Light& a, const dtvr::Light& b) {
  CHECK(a.direction == b.direction);
  CHECK(a.color == b.color);
  CHECK(a.ambient == b.ambient);
  CHECK(a.scattering.given == b.scattering.given);
  CHECK(a.scattering.albedo == b.scattering.albedo);
  CHECK(a.scattering.indirect_attenuation == b.scattering.indirect_attenuation);
  CHECK(a.scattering.spread == b.scattering.spread);
  CHECK(a.scattering.spread_given == b.scattering.spread_given);
}

void check_same_quality(const dtvr::Quality& a, const dtvr::Quality& b) {
  CHECK(a.slice_spacing == b.slice_spacing);
  CHECK(a.slice_spacing_auto == b.slice_spacing_auto);
  CHECK(a.light_resolution == b.light_resolution);
  CHECK(a.light_resolution_given == b.light_resolution_given);
  CHECK(a.error_target == b.error_target);
  CHECK(a.early_termination == b.early_termination);
  CHECK(a.tf_table_size == b.tf_table_size);
  CHECK(a.light_midpoint == b.light_midpoint);
  CHECK(a.preintegrated == b.preintegrated);
  CHECK(a.sub_samples == b.sub_samples);
}

void check_same_scene(const Scene& a, const Scene& b) {
  check_same_volume(a.volume, b.volume);
  check_same_view(a, b);
  check_same_light(a.light, b.light);
  check_same_quality(a.quality, b.quality);
}

// Written, dumped as text (as GET /api/scene sends it), read again from another folder.
Scene round_trip(const Scene& s) {
  return dtvr::parse_scene(json::parse(dtvr::scene_to_json(s).dump()), "/elsewhere");
}

// Every key with a value other than its default, the volume a raw file.
json raw_scene() {
  return json::parse(R"({
    "volume": { "file": "/data/head.raw", "dims": [64, 32, 16], "type": "int16",
                "endian": "big", "spacing": [0.5, 0.75, 2], "range": [-100, 900] },
    "transfer_function": { "points": [[0.0, 0, 0, 0, 0], [0.1, 0.3, 0.7, 0.6, 0.05],
                                      [0.1, 2, 1, 1, 0.1], [1.0, 1, 1, 1, 0.3]],
                           "reference_distance": 1.5 },
    "camera": { "projection": "orthographic", "eye": [0.1, -600.3, 10], "target": [1, 2, 3],
                "up": [0, 1, 1], "height": 123.456 },
    "light": { "direction": [0, 0, 1], "color": [0.5, 1, 2], "ambient": 0.25,
               "scattering": { "albedo": 0.6, "indirect_attenuation": [0.1, 0.2, 0.9],
                               "spread": 1.75 } },
    "image": { "width": 320, "height": 200, "background": [0.1, 0.2, 0.3, 0.5] },
    "quality": { "slice_spacing": 0.25, "light_resolution": 256, "error_target": 0.01,
                 "early_termination": false, "tf_table_size": 1024, "light_midpoint": false,
                 "preintegrated": true, "sub_samples": 3 },
    "distribution": { "bricks": [2, 3, 1] }
  })");
}

std::vector<std::filesystem::path> scene_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(DTVR_SOURCE_DIR) / "scenes"))
    if (e.path().extension() == ".json") files.push_back(e.path());
  return files;
}

dtvr::Volume volume_with_spacing(const glm::dvec3& spacing) {
  dtvr::Volume v;
  v.dims = glm::ivec3(4);
  v.spacing = spacing;
  return v;
}

std::string patch_error(const json& current, const json& patch) {
  try {
    dtvr::patch_scene_json(current, patch, "/");
  } catch (const dtvr::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("scene_to_json round-trips the default scene", "[scene_json]") {
  const Scene s = dtvr::default_scene();
  check_same_scene(s, round_trip(s));
  const json j = dtvr::scene_to_json(s);
  CHECK(j["volume"] == json::parse(R"({"procedural": "head_phantom", "dims": [128, 128, 128]})"));
  CHECK(j["quality"]["slice_spacing"] == "auto");
  CHECK(j["quality"]["light_resolution"] == 512);  // given by the default scene
  CHECK_FALSE(j["quality"].contains("error_target"));
  CHECK(j["camera"]["fov_y_deg"] == 22.0);
  CHECK_FALSE(j["camera"].contains("height"));
}

TEST_CASE("scene_to_json round-trips every scene in scenes/", "[scene_json]") {
  const auto files = scene_files();
  REQUIRE(files.size() >= 5);
  for (const auto& file : files) {
    INFO(file.string());
    const Scene s = dtvr::load_scene_file(file.string());
    check_same_scene(s, round_trip(s));
    const json j = dtvr::scene_to_json(s);
    if (s.volume.procedural.empty())
      CHECK(std::filesystem::path(j["volume"]["file"].get<std::string>()).is_absolute());
    // A resolved scene still leaves the volume-dependent choices open.
    Scene resolved = s;
    dtvr::resolve_scene(resolved, volume_with_spacing({0.5, 1.0, 2.0}));
    CHECK(dtvr::scene_to_json(resolved) == j);
  }
}

TEST_CASE("scene_to_json writes every key of a raw, orthographic, translucent scene",
          "[scene_json]") {
  const json given = raw_scene();
  const Scene s = dtvr::parse_scene(given, "/");
  check_same_scene(s, round_trip(s));
  CHECK(dtvr::scene_to_json(s) == given);
}

TEST_CASE("scene_to_json leaves out what resolve_scene chose", "[scene_json]") {
  json given = raw_scene();
  given["volume"].erase("spacing");
  given["transfer_function"].erase("reference_distance");
  given["light"]["scattering"].erase("spread");
  given["quality"]["slice_spacing"] = "auto";
  given["quality"].erase("light_resolution");
  given["quality"].erase("error_target");
  const Scene s = dtvr::parse_scene(given, "/");
  Scene resolved = s;
  dtvr::resolve_scene(resolved, volume_with_spacing({0.5, 0.75, 2.0}));
  REQUIRE(resolved.quality.slice_spacing == 0.25);
  REQUIRE(resolved.light.scattering.spread == 1.0);
  CHECK(dtvr::scene_to_json(resolved) == given);
  check_same_scene(s, round_trip(resolved));
  // A spacing of 0 or less also means "auto", whoever set it.
  resolved.quality.slice_spacing_auto = false;
  resolved.quality.slice_spacing = 0.0;
  CHECK(dtvr::scene_to_json(resolved)["quality"]["slice_spacing"] == "auto");
}

TEST_CASE("scene_to_json writes the volume path absolute", "[scene_json]") {
  json given = raw_scene();
  given["volume"]["file"] = "data/../head.raw";
  const Scene s = dtvr::parse_scene(given, "scenes");
  CHECK(dtvr::scene_to_json(s)["volume"]["file"] ==
        (std::filesystem::current_path() / "scenes/head.raw").string());
}

TEST_CASE("scene_to_json of a scene without a volume reads back as an error", "[scene_json]") {
  const json j = dtvr::scene_to_json(Scene{});
  CHECK(j["volume"] == json::parse(R"({"file": ""})"));
  CHECK(patch_error(j, json::object()) == "volume.file: must not be empty");
}

TEST_CASE("scene_to_json keeps doubles and light directions to the bit", "[scene_json]") {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  json given = raw_scene();
  for (int i = 0; i < 200; ++i) {
    const glm::dvec3 v(u(random), u(random), u(random));
    given["light"]["direction"] = {v.x, v.y, v.z};
    given["camera"]["eye"] = {v.x / 3.0, v.y * 1e7, v.z * 1e-9};
    const Scene s = dtvr::parse_scene(given, "/");
    const Scene back = round_trip(s);
    CHECK(back.light.direction == s.light.direction);
    CHECK(back.camera.eye == s.camera.eye);
  }
}

TEST_CASE("patch_scene_json merges a patch and returns the canonical scene", "[scene_json]") {
  const json current = dtvr::scene_to_json(dtvr::default_scene());
  Scene parsed;
  const json out = dtvr::patch_scene_json(
      current, json::parse(R"({"camera": {"eye": [1, 2, 3]}, "image": {"width": 64}})"), "/",
      &parsed);
  CHECK(parsed.camera.eye == glm::dvec3(1, 2, 3));
  CHECK(parsed.image.width == 64);
  CHECK(out["camera"]["eye"] == json::array({1.0, 2.0, 3.0}));
  CHECK(out["light"] == current["light"]);
  CHECK(out == dtvr::scene_to_json(parsed));
  // Switching projection needs the other size key removed: the reader rejects it.
  const json ortho = dtvr::patch_scene_json(
      current, json::parse(R"({"camera": {"projection": "orthographic", "height": 50,
                                          "fov_y_deg": null}})"), "/");
  CHECK(ortho["camera"]["height"] == 50.0);
  CHECK_FALSE(ortho["camera"].contains("fov_y_deg"));
}

TEST_CASE("patch_scene_json removes a key patched with null", "[scene_json]") {
  const json current = dtvr::scene_to_json(dtvr::parse_scene(raw_scene(), "/"));
  Scene parsed;
  const json out = dtvr::patch_scene_json(current, json::parse(R"({"light": {"scattering": null}})"),
                                          "/", &parsed);
  CHECK_FALSE(parsed.light.scattering.given);
  CHECK_FALSE(out["light"].contains("scattering"));
  const json no_spread = dtvr::patch_scene_json(
      current, json::parse(R"({"light": {"scattering": {"spread": null}}})"), "/", &parsed);
  CHECK_FALSE(parsed.light.scattering.spread_given);
  CHECK(no_spread["light"]["scattering"] ==
        json::parse(R"({"albedo": 0.6, "indirect_attenuation": [0.1, 0.2, 0.9]})"));
}

TEST_CASE("patch_scene_json rejects bad patches with parse_scene's line", "[scene_json]") {
  const json current = dtvr::scene_to_json(dtvr::default_scene());
  const json before = current;
  const json bad_fov = json::parse(R"({"camera": {"fov_y_deg": 200}})");
  CHECK(patch_error(current, bad_fov) == "camera.fov_y_deg: expected a number in (0, 180)");
  CHECK(patch_error(current, json::array({1, 2})) == "scene patch: expected a JSON object");
  CHECK(patch_error(current, json("camera")) == "scene patch: expected a JSON object");
  CHECK(patch_error(current, json::parse(R"({"camera": {"zoom": 2}})")) ==
        "camera.zoom: unknown key");
  CHECK(patch_error(current, json::parse(R"({"lights": {}})")) == "lights: unknown key");
  CHECK(patch_error(current, json::parse(R"({"camera": {"projection": "orthographic",
                                                         "height": 5}})")) ==
        "camera.fov_y_deg: not allowed with orthographic projection");
  CHECK(current == before);
}
