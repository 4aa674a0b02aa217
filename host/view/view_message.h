// The messages the viewer's page sends on its WebSocket (docs/viewer.md): today only
// {"type": "patch", "patch": {...}, "interactive": bool, "t": number}. Parsing is apart
// from the socket (ws_session.h) so that it can be tested and fuzzed on its own.
#pragma once
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace dtvr {

struct PatchMessage {
  nlohmann::json patch;  // a JSON object: the scene's merge patch
  bool interactive = false;
  std::optional<double> t;
};

// The patch message in `text`, checked. Throws dtvr::Error with the line the page shows
// ("message: invalid JSON", "patch message: ...").
PatchMessage parse_view_message(const std::string& text);

}  // namespace dtvr
