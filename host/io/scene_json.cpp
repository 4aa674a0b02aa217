// Writes a Scene back as the scene file parse_scene reads (host/io/scene_file.cpp): one
// writer per section, each the mirror of its reader. Doubles are stored as they are;
// nlohmann dumps them in the shortest form that reads back to the same bits.
#include "host/io/scene_json.h"

#include <filesystem>
#include <utility>

#include "host/core/error.h"
#include "host/io/scene_file.h"

namespace dtvr {
namespace {

using nlohmann::json;

json array_of(const glm::dvec2& v) { return json::array({v.x, v.y}); }
json array_of(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }
json array_of(const glm::dvec4& v) { return json::array({v.x, v.y, v.z, v.w}); }
json array_of(const glm::ivec3& v) { return json::array({v.x, v.y, v.z}); }

json volume_json(const VolumeDesc& d) {
  json j = json::object();
  // The viewer's scene is fetched by tools running elsewhere than its folder. An empty
  // name (a Scene built in code) stays empty: absolute() throws on it, the reader names it.
  if (!d.procedural.empty())
    j["procedural"] = d.procedural;
  else if (d.file.empty())
    j["file"] = "";
  else
    j["file"] = std::filesystem::absolute(d.file).lexically_normal().string();
  if (!d.dataset.empty()) j["dataset"] = d.dataset;
  if (d.dims) j["dims"] = array_of(*d.dims);
  if (d.type) j["type"] = voxel_type_name(*d.type);
  if (d.big_endian) j["endian"] = "big";
  if (d.spacing) j["spacing"] = array_of(*d.spacing);
  if (d.range) j["range"] = array_of(*d.range);
  return j;
}

json transfer_function_json(const Scene& scene) {
  json points = json::array();
  for (const auto& p : scene.transfer_function.points) points.push_back(p);
  json j = {{"points", std::move(points)}};
  // Otherwise the spacing of the volume in force, which resolve_scene may have filled in.
  if (scene.reference_distance_given)
    j["reference_distance"] = scene.transfer_function.reference_distance;
  return j;
}

json camera_json(const Camera& c) {
  const bool perspective = c.projection == Projection::Perspective;
  json j = {{"projection", perspective ? "perspective" : "orthographic"},
            {"eye", array_of(c.eye)},
            {"target", array_of(c.target)},
            {"up", array_of(c.up)}};
  // The reader rejects the other projection's size key.
  if (perspective)
    j["fov_y_deg"] = c.fov_y_deg;
  else
    j["height"] = c.height;
  return j;
}

json scattering_json(const Scattering& s) {
  json j = {{"albedo", s.albedo}, {"indirect_attenuation", array_of(s.indirect_attenuation)}};
  if (s.spread_given) j["spread"] = s.spread;
  return j;
}

json light_json(const Light& l) {
  json j = {{"direction", array_of(l.direction)},
            {"color", array_of(l.color)},
            {"ambient", l.ambient}};
  if (l.scattering.given) j["scattering"] = scattering_json(l.scattering);
  return j;
}

json image_json(const ImageDesc& im) {
  return {{"width", im.width}, {"height", im.height}, {"background", array_of(im.background)}};
}

json quality_json(const Quality& q) {
  // resolve_scene turns "auto" into a number and says so; the file keeps saying "auto".
  const bool automatic = q.slice_spacing <= 0.0 || q.slice_spacing_auto;
  json j = {{"slice_spacing", automatic ? json("auto") : json(q.slice_spacing)},
            {"early_termination", q.early_termination},
            {"tf_table_size", q.tf_table_size},
            {"light_midpoint", q.light_midpoint},
            {"preintegrated", q.preintegrated},
            {"sub_samples", q.sub_samples}};
  if (q.light_resolution_given) j["light_resolution"] = q.light_resolution;
  if (q.error_target > 0.0) j["error_target"] = q.error_target;
  return j;
}

}  // namespace

json scene_to_json(const Scene& scene) {
  return {{"volume", volume_json(scene.volume)},
          {"transfer_function", transfer_function_json(scene)},
          {"camera", camera_json(scene.camera)},
          {"light", light_json(scene.light)},
          {"image", image_json(scene.image)},
          {"quality", quality_json(scene.quality)},
          {"distribution", {{"bricks", array_of(scene.distribution.bricks)}}}};
}

json patch_scene_json(const json& current, const json& patch, const std::string& base_dir,
                      Scene* parsed) {
  // RFC 7386 would let a non-object patch replace the whole document.
  if (!patch.is_object()) throw Error("scene patch: expected a JSON object");
  json merged = current;
  merged.merge_patch(patch);
  Scene scene = parse_scene(merged, base_dir);
  json canonical = scene_to_json(scene);
  if (parsed) *parsed = std::move(scene);
  return canonical;
}

}  // namespace dtvr
