// Fuzz target: scene files (SPEC §4) and the viewer's scene patches. Bytes that parse as
// JSON go through the validator (parse_scene) and, as a merge patch, through
// patch_scene_json onto the default scene; a rejection must be a dtvr::Error (any other
// exception escapes and libFuzzer reports it). An accepted scene must survive its own
// canonical form: scene_to_json and parse_scene are inverses (scene_json.h).
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "host/core/error.h"
#include "host/io/scene_file.h"
#include "host/io/scene_json.h"

namespace {

void check_round_trip(const dtvr::Scene& scene) {
  const nlohmann::json canonical = dtvr::scene_to_json(scene);
  if (dtvr::scene_to_json(dtvr::parse_scene(canonical, "/tmp")) != canonical) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception&) {  // as load_scene_file: not JSON
    return 0;
  }
  try {
    check_round_trip(dtvr::parse_scene(j, "/tmp"));
  } catch (const dtvr::Error&) {
  }
  static const nlohmann::json current = dtvr::scene_to_json(dtvr::default_scene());
  try {
    dtvr::Scene parsed;
    const nlohmann::json next = dtvr::patch_scene_json(current, j, "/tmp", &parsed);
    if (next != dtvr::scene_to_json(parsed)) std::abort();
  } catch (const dtvr::Error&) {
  }
  return 0;
}
