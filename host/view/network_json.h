// JSON that arrives over the network (POST /api/scene bodies, WebSocket messages), parsed
// with a bound on nesting: nlohmann::json copies, compares, merges and destroys values
// recursively, so a body of 100000 nested brackets (600 KB, under the 1 MiB limit)
// overflows the stack. Scene files nest 4 levels deep; 64 is room for anything a page sends.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace dtvr {

constexpr int kMaxNetworkJsonDepth = 64;

// Throws dtvr::Error("WHAT: invalid JSON") or ("WHAT: nested deeper than 64 levels").
nlohmann::json parse_network_json(const std::string& text, const std::string& what);

}  // namespace dtvr
