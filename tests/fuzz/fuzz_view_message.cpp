// Fuzz target: what the viewer's page sends on its WebSocket (view_message.h). Any text
// must parse into a patch message or be a dtvr::Error (the line the page is sent back);
// an accepted patch then goes through the scene validator, as ws_session.cpp applies it.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "host/core/error.h"
#include "host/io/scene_file.h"
#include "host/io/scene_json.h"
#include "host/view/view_message.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const nlohmann::json current = dtvr::scene_to_json(dtvr::default_scene());
  try {
    const dtvr::PatchMessage m = dtvr::parse_view_message(std::string(reinterpret_cast<const char*>(data), size));
    if (!m.patch.is_object()) std::abort();
    dtvr::patch_scene_json(current, m.patch, "/tmp");
  } catch (const dtvr::Error&) {
  }
  return 0;
}
