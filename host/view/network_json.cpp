#include "host/view/network_json.h"

#include "host/core/error.h"

namespace dtvr {

nlohmann::json parse_network_json(const std::string& text, const std::string& what) {
  // The parser itself keeps its own stack; the callback stops it at the first value
  // nested too deep, before a value that deep exists.
  struct TooDeep {};
  const nlohmann::json::parser_callback_t bound = [](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (depth > kMaxNetworkJsonDepth) throw TooDeep{};
    return true;
  };
  try {
    return nlohmann::json::parse(text, bound);
  } catch (const nlohmann::json::exception&) {  // parse_error, or out_of_range for a number like 1e999
    throw Error(what + ": invalid JSON");
  } catch (const TooDeep&) {
    throw Error(what + ": nested deeper than " + std::to_string(kMaxNetworkJsonDepth) + " levels");
  }
}

}  // namespace dtvr
