#include "host/view/view_message.h"

#include "host/core/error.h"
#include "host/view/network_json.h"

namespace dtvr {

namespace {

PatchMessage read_patch_message(const nlohmann::json& m) {
  PatchMessage p;
  if (!m.contains("patch") || !m["patch"].is_object()) throw Error("patch message: \"patch\" must be a JSON object");
  p.patch = m["patch"];
  if (m.contains("interactive")) {
    if (!m["interactive"].is_boolean()) throw Error("patch message: \"interactive\" must be true or false");
    p.interactive = m["interactive"].get<bool>();
  }
  if (m.contains("t") && !m["t"].is_null()) {
    if (!m["t"].is_number()) throw Error("patch message: \"t\" must be a number");
    p.t = m["t"].get<double>();
  }
  return p;
}

}  // namespace

PatchMessage parse_view_message(const std::string& text) {
  const nlohmann::json m = parse_network_json(text, "message");
  // value() with a JSON default: a "type" that is not a string compares unequal rather
  // than throwing the library's type_error.
  if (!m.is_object() || m.value("type", nlohmann::json()) != "patch") throw Error("expected {\"type\": \"patch\", ...}");
  return read_patch_message(m);
}

}  // namespace dtvr
