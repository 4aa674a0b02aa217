// Scene files (SPEC §4): reading and validating the JSON that says what to render and
// how well, the embedded default scene, and the defaults that depend on the loaded volume.
// Every value is read through one small set of typed getters, so that every error has the
// same form, "<key path>: <what is wrong>", on one line (SPEC §5).
#include "host/io/scene_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <sstream>
#include <vector>

#include "host/core/camera.h"
#include "host/core/error.h"
#include "host/io/data_root.h"
#include "host/io/hdf5_reader.h"
#include "host/io/procedural.h"

namespace dtvr {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The embedded default scene: a procedural head phantom whose soft tissue is a faint
// warm haze and whose bone is ivory and fairly opaque, lit from the upper front right so
// that the skull casts visible volumetric shadows. It goes through parse_scene like any
// file, so it cannot drift out of what the validator accepts. Pre-integrated: the
// phantom's 8-bit soft edges alias at half-voxel point samples into a wood-grain
// cross-hatch on the skin; segments remove it (docs/accuracy.md, "The default quality").
const char* const kDefaultSceneJson = R"json({
  "volume": { "procedural": "head_phantom", "dims": [128, 128, 128] },
  "transfer_function": {
    "points": [
      [0.00, 0.00, 0.00, 0.00, 0.000],
      [0.20, 0.90, 0.40, 0.30, 0.000],
      [0.30, 0.95, 0.45, 0.35, 0.012],
      [0.34, 0.95, 0.50, 0.40, 0.012],
      [0.40, 1.00, 0.80, 0.30, 0.060],
      [0.48, 1.00, 0.85, 0.35, 0.060],
      [0.55, 1.00, 0.90, 0.80, 0.000],
      [0.75, 0.90, 0.95, 1.00, 0.000],
      [1.00, 0.90, 0.95, 1.00, 0.050]
    ]
  },
  "camera": { "projection": "perspective", "eye": [180, -380, 140], "target": [0, 0, 0],
              "up": [0, 0, 1], "fov_y_deg": 22 },
  "light": { "direction": [-1.0, -0.1, 0.45], "color": [1, 1, 1], "ambient": 0.08 },
  "image": { "width": 512, "height": 512, "background": [0.08, 0.08, 0.1, 1] },
  "quality": { "slice_spacing": "auto", "light_resolution": 512, "early_termination": true,
               "preintegrated": true }
})json";

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error(path + ": " + what);
}

std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string element(const std::string& path, size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// Shortest decimal form of a bound, for messages ("180", "0.5", "16384").
std::string format_number(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

// A closed or open interval of accepted values, and its wording in error messages.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;

  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string describe() const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      return "in " + std::string(lo_open ? "(" : "[") + format_number(lo) + ", " +
             format_number(hi) + (hi_open ? ")" : "]");
    if (has_lo) return std::string(lo_open ? "> " : ">= ") + format_number(lo);
    if (has_hi) return std::string(hi_open ? "< " : "<= ") + format_number(hi);
    return "";
  }
};

// "expected a number in (0, 180)", "expected an integer >= 1", "expected a finite number".
std::string expected(const char* noun, const Range& range) {
  const std::string bounds = range.describe();
  return bounds.empty()
             ? std::string("expected a finite ") + noun
             : std::string("expected ") + (noun[0] == 'i' ? "an " : "a ") + noun + " " + bounds;
}

const Range kFinite{};
const Range kPositive{0.0, kInf, true, false};
const Range kNonNegative{0.0, kInf, false, false};
const Range kUnit{0.0, 1.0, false, false};

// --- Objects and keys ---

// Checks that j is an object holding only `allowed` keys.
void check_object(const json& j, const std::string& path,
                  std::initializer_list<const char*> allowed) {
  if (!j.is_object()) fail(path.empty() ? "scene" : path, "expected an object");
  for (const auto& item : j.items()) {
    const bool known =
        std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return item.key() == k; });
    if (!known) fail(child(path, item.key()), "unknown key");
  }
}

// The value of an optional key, or nullptr.
const json* find(const json& j, const char* key) {
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

const json& require(const json& j, const std::string& path, const char* key) {
  const json* v = find(j, key);
  if (!v) fail(child(path, key), "missing (required)");
  return *v;
}

// --- Typed getters: every scalar and vector in a scene is read through these ---

double read_number(const json& v, const std::string& path, const Range& range) {
  // JSON booleans are not numbers for nlohmann either; strings are rejected likewise.
  if (!v.is_number() || !range.contains(v.get<double>())) fail(path, expected("number", range));
  return v.get<double>();
}

// Accepts JSON integers and floats with an integral value (2.0, as some writers emit).
// hi = kNoLimit reads as "no upper bound" in the message.
constexpr int kNoLimit = std::numeric_limits<int>::max();
int read_int(const json& v, const std::string& path, int lo, int hi = kNoLimit) {
  const Range range{double(lo), hi == kNoLimit ? kInf : double(hi)};
  if (!v.is_number()) fail(path, expected("integer", range));
  const double d = v.get<double>();
  if (!std::isfinite(d) || d != std::floor(d) || d < lo || d > hi)
    fail(path, expected("integer", range));
  return int(d);
}

bool read_bool(const json& v, const std::string& path) {
  if (!v.is_boolean()) fail(path, "expected true or false");
  return v.get<bool>();
}

std::string read_string(const json& v, const std::string& path) {
  if (!v.is_string()) fail(path, "expected a string");
  return v.get<std::string>();
}

// One of a fixed set of words; returns its index in `choices`.
size_t read_choice(const json& v, const std::string& path,
                   std::initializer_list<const char*> choices) {
  std::string list;
  for (const char* c : choices) list += std::string(list.empty() ? "" : ", ") + "\"" + c + "\"";
  if (v.is_string()) {
    size_t i = 0;
    for (const char* c : choices) {
      if (v.get<std::string>() == c) return i;
      ++i;
    }
  }
  fail(path, "expected one of " + list);
}

// An array of exactly n numbers, each in `range`.
std::vector<double> read_numbers(const json& v, const std::string& path, size_t n,
                                 const Range& range) {
  if (!v.is_array() || v.size() != n)
    fail(path, "expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = read_number(v[i], element(path, i), range);
  return out;
}

glm::dvec3 read_vec3(const json& v, const std::string& path, const Range& range = kFinite) {
  const auto n = read_numbers(v, path, 3, range);
  return {n[0], n[1], n[2]};
}

glm::ivec3 read_ivec3(const json& v, const std::string& path, int lo, int hi = kNoLimit) {
  if (!v.is_array() || v.size() != 3) fail(path, "expected an array of 3 integers");
  glm::ivec3 out;
  for (size_t i = 0; i < 3; ++i) out[int(i)] = read_int(v[i], element(path, i), lo, hi);
  return out;
}

glm::dvec3 read_nonzero_vec3(const json& v, const std::string& path) {
  const glm::dvec3 d = read_vec3(v, path);
  if (d == glm::dvec3(0.0)) fail(path, "must be non-zero");
  return d;
}

// --- Sections ---

// volume.dataset (a dtvr key): an HDF5 file's dataset, so only with an HDF5 file.
std::string read_dataset(const json& v, const std::string& path, const std::string& file) {
  const std::string name = read_string(v, path);
  if (name.empty()) fail(path, "must not be empty");
  if (!is_hdf5_file(file)) fail(path, "only for an HDF5 file (.h5, .hdf5), not " + file);
  return name;
}

VolumeDesc read_volume(const json& j, const std::string& base_dir) {
  const std::string path = "volume";
  check_object(j, path, {"file", "procedural", "dataset", "dims", "type", "endian", "spacing", "range"});
  VolumeDesc d;
  const json* file = find(j, "file");
  const json* procedural = find(j, "procedural");
  if (bool(file) == bool(procedural))
    fail(path, "needs exactly one of \"file\" and \"procedural\"");
  if (file) {
    const std::string name = read_string(*file, child(path, "file"));
    if (name.empty()) fail(child(path, "file"), "must not be empty");
    // operator/ keeps an absolute name as it is and anchors a relative one at base_dir.
    d.file = (std::filesystem::path(base_dir) / expand_data_root(name)).lexically_normal().string();
  } else {
    d.procedural = read_string(*procedural, child(path, "procedural"));
    const auto names = procedural_names();
    if (std::find(names.begin(), names.end(), d.procedural) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      fail(child(path, "procedural"),
           "unknown volume \"" + d.procedural + "\" (one of " + list + ")");
    }
    // A generated volume has no size of its own, and its type and byte order are fixed.
    if (!find(j, "dims")) fail(child(path, "dims"), "missing (required with procedural)");
    for (const char* key : {"type", "endian", "dataset"})
      if (find(j, key)) fail(child(path, key), "not allowed with procedural");
  }
  if (const json* v = find(j, "dataset")) d.dataset = read_dataset(*v, child(path, "dataset"), d.file);
  if (const json* v = find(j, "dims")) d.dims = read_ivec3(*v, child(path, "dims"), 1);
  if (const json* v = find(j, "type")) {
    static const VoxelType types[] = {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16,
                                      VoxelType::Float32};
    d.type = types[read_choice(*v, child(path, "type"), {"uint8", "int16", "uint16", "float32"})];
  }
  if (const json* v = find(j, "endian"))
    d.big_endian = read_choice(*v, child(path, "endian"), {"little", "big"}) == 1;
  if (const json* v = find(j, "spacing"))
    d.spacing = read_vec3(*v, child(path, "spacing"), kPositive);
  if (const json* v = find(j, "range")) {
    const auto r = read_numbers(*v, child(path, "range"), 2, kFinite);
    if (r[0] > r[1]) fail(child(path, "range"), "expected [lo, hi] with lo <= hi");
    d.range = glm::dvec2(r[0], r[1]);
  }
  return d;
}

void read_transfer_function(const json& j, Scene& scene) {
  const std::string path = "transfer_function";
  check_object(j, path, {"points", "reference_distance"});
  const std::string points_path = child(path, "points");
  const json& points = require(j, path, "points");
  if (!points.is_array() || points.empty())
    fail(points_path, "expected a non-empty array of [x, r, g, b, a] points");
  TransferFunction& tf = scene.transfer_function;
  tf.points.clear();
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string p = element(points_path, i);
    const json& point = points[i];
    if (!point.is_array() || point.size() != 5) fail(p, "expected [x, r, g, b, a] (5 numbers)");
    // x and a are in [0, 1]; colours are albedos that may exceed 1 but not go negative.
    const Range ranges[5] = {kUnit, kNonNegative, kNonNegative, kNonNegative, kUnit};
    std::array<double, 5> values;
    for (size_t k = 0; k < 5; ++k) values[k] = read_number(point[k], element(p, k), ranges[k]);
    if (!tf.points.empty() && values[0] < tf.points.back()[0]) fail(p, "x must be non-decreasing");
    tf.points.push_back(values);
  }
  if (const json* v = find(j, "reference_distance")) {
    tf.reference_distance = read_number(*v, child(path, "reference_distance"), kPositive);
    scene.reference_distance_given = true;
  }
}

Camera read_camera(const json& j) {
  const std::string path = "camera";
  check_object(j, path, {"projection", "eye", "target", "up", "fov_y_deg", "height"});
  Camera c;
  c.projection = read_choice(require(j, path, "projection"), child(path, "projection"),
                             {"perspective", "orthographic"}) == 0
                     ? Projection::Perspective
                     : Projection::Orthographic;
  c.eye = read_vec3(require(j, path, "eye"), child(path, "eye"));
  c.target = read_vec3(require(j, path, "target"), child(path, "target"));
  if (const json* v = find(j, "up")) c.up = read_nonzero_vec3(*v, child(path, "up"));
  // Each projection has its own size parameter; the other one would be silently ignored.
  const bool perspective = c.projection == Projection::Perspective;
  const char* size_key = perspective ? "fov_y_deg" : "height";
  const char* other_key = perspective ? "height" : "fov_y_deg";
  if (find(j, other_key))
    fail(child(path, other_key), std::string("not allowed with ") +
                                     (perspective ? "perspective" : "orthographic") +
                                     " projection");
  const json& size = require(j, path, size_key);
  if (perspective)
    c.fov_y_deg = read_number(size, child(path, size_key), Range{0.0, 180.0, true, true});
  else
    c.height = read_number(size, child(path, size_key), kPositive);

  if (c.eye == c.target) fail(child(path, "target"), "must differ from camera.eye");
  // The renderer builds its basis with make_camera_basis; asking it here keeps the
  // "parallel" tolerance in one place. Its message has no key path, hence the rewording.
  try {
    make_camera_basis(c, 1, 1);
  } catch (const Error&) {
    fail(child(path, "up"), "parallel to the view direction");
  }
  return c;
}

Scattering read_scattering(const json& j, const std::string& path) {
  check_object(j, path, {"albedo", "indirect_attenuation", "spread"});
  Scattering s;
  s.given = true;
  if (const json* v = find(j, "albedo")) s.albedo = read_number(*v, child(path, "albedo"), kUnit);
  if (const json* v = find(j, "indirect_attenuation"))
    s.indirect_attenuation = read_vec3(*v, child(path, "indirect_attenuation"), kUnit);
  if (const json* v = find(j, "spread")) {
    s.spread = read_number(*v, child(path, "spread"), kNonNegative);
    s.spread_given = true;
  }
  return s;
}

Light read_light(const json& j) {
  const std::string path = "light";
  check_object(j, path, {"direction", "color", "ambient", "scattering"});
  Light l;
  l.direction = read_nonzero_vec3(require(j, path, "direction"), child(path, "direction"));
  // glm::normalize moves an already unit vector by an ulp about half the time; keeping one
  // that is unit to 1e-12 (far below float precision) lets a scene written back out
  // (host/io/scene_json.h) read in again to the same bits.
  if (std::abs(glm::dot(l.direction, l.direction) - 1.0) > 1e-12)
    l.direction = glm::normalize(l.direction);
  if (const json* v = find(j, "color")) l.color = read_vec3(*v, child(path, "color"), kNonNegative);
  if (const json* v = find(j, "ambient"))
    l.ambient = read_number(*v, child(path, "ambient"), kUnit);
  if (const json* v = find(j, "scattering")) l.scattering = read_scattering(*v, child(path, "scattering"));
  return l;
}

ImageDesc read_image(const json& j) {
  const std::string path = "image";
  check_object(j, path, {"width", "height", "background"});
  constexpr int kMaxSize = 16384;
  ImageDesc im;
  im.width = read_int(require(j, path, "width"), child(path, "width"), 1, kMaxSize);
  im.height = read_int(require(j, path, "height"), child(path, "height"), 1, kMaxSize);
  if (const json* v = find(j, "background")) {
    const auto b = read_numbers(*v, child(path, "background"), 4, kUnit);
    im.background = glm::dvec4(b[0], b[1], b[2], b[3]);
  }
  return im;
}

Quality read_quality(const json& j) {
  const std::string path = "quality";
  check_object(j, path,
               {"slice_spacing", "light_resolution", "early_termination", "tf_table_size",
                "light_midpoint", "error_target", "preintegrated", "sub_samples"});
  Quality q;
  if (const json* v = find(j, "slice_spacing")) {
    const bool is_auto = v->is_string() && v->get<std::string>() == "auto";
    if (!is_auto && !(v->is_number() && kPositive.contains(v->get<double>())))
      fail(child(path, "slice_spacing"), "expected a number > 0 or \"auto\"");
    q.slice_spacing = is_auto ? 0.0 : v->get<double>();  // 0: resolved by resolve_scene
  }
  if (const json* v = find(j, "light_resolution")) {
    q.light_resolution = read_int(*v, child(path, "light_resolution"), 2, 8192);
    q.light_resolution_given = true;
  }
  if (const json* v = find(j, "error_target")) {
    if (!v->is_number() || !(v->get<double>() > 0) || !(v->get<double>() < 1))
      fail(child(path, "error_target"), "expected a number in (0, 1)");
    q.error_target = v->get<double>();
  }
  if (const json* v = find(j, "early_termination"))
    q.early_termination = read_bool(*v, child(path, "early_termination"));
  if (const json* v = find(j, "tf_table_size"))
    q.tf_table_size = read_int(*v, child(path, "tf_table_size"), 2, 65536);
  if (const json* v = find(j, "light_midpoint"))
    q.light_midpoint = read_bool(*v, child(path, "light_midpoint"));
  if (const json* v = find(j, "preintegrated"))
    q.preintegrated = read_bool(*v, child(path, "preintegrated"));
  if (const json* v = find(j, "sub_samples")) q.sub_samples = read_int(*v, child(path, "sub_samples"), 1, 16);
  return q;
}

Distribution read_distribution(const json& j) {
  const std::string path = "distribution";
  check_object(j, path, {"bricks"});
  Distribution d;
  if (const json* v = find(j, "bricks")) {
    d.bricks = read_ivec3(*v, child(path, "bricks"), 1);
    d.given = true;
  }
  return d;
}

}  // namespace

Scene parse_scene(const json& j, const std::string& base_dir) {
  check_object(
      j, "",
      {"volume", "transfer_function", "camera", "light", "image", "quality", "distribution"});
  Scene s;
  s.volume = read_volume(require(j, "", "volume"), base_dir);
  read_transfer_function(require(j, "", "transfer_function"), s);
  s.camera = read_camera(require(j, "", "camera"));
  s.light = read_light(require(j, "", "light"));
  s.image = read_image(require(j, "", "image"));
  if (const json* v = find(j, "quality")) s.quality = read_quality(*v);
  if (const json* v = find(j, "distribution")) s.distribution = read_distribution(*v);
  return s;
}

Scene load_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  // A folder opens as a stream on Linux but cannot be read; treat it like a missing file.
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec))
    throw Error(path + ": cannot read scene file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path + ": cannot read scene file");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
    std::string message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');
    std::replace(message.begin(), message.end(), '\r', ' ');
    throw Error(path + ": invalid JSON: " + message);
  }
  return parse_scene(j, std::filesystem::path(path).parent_path().string());
}

Scene default_scene() { return parse_scene(json::parse(kDefaultSceneJson), ""); }

void resolve_scene(Scene& scene, const Volume& volume) {
  const double min_spacing = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
  if (!scene.reference_distance_given) scene.transfer_function.reference_distance = min_spacing;
  if (scene.quality.slice_spacing <= 0.0) {
    scene.quality.slice_spacing = 0.5 * min_spacing;
    scene.quality.slice_spacing_auto = true;
  }
  Scattering& scattering = scene.light.scattering;
  if (scattering.given && !scattering.spread_given) scattering.spread = 2.0 * min_spacing;
}

}  // namespace dtvr
