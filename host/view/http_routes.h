// The viewer's HTTP API (SPEC §7): the token check and one handler per path.
#pragma once
#include <functional>
#include <string>

#include "host/view/server_context.h"

namespace dtvr {

// The path of a request target without its query ("/api/scene?token=x" -> "/api/scene").
std::string target_path(const std::string& target);
// The value of query parameter `name`, "" if absent (tokens are URL-safe: no decoding).
std::string query_value(const std::string& target, const std::string& name);
// Whether the request carries the token (?token=T or Authorization: Bearer T).
bool authorized(const HttpRequest& request, const std::string& token);

HttpResponse json_response(const HttpRequest& request, http::status status, const nlohmann::json& body);
HttpResponse error_response(const HttpRequest& request, http::status status, const std::string& message);

// Answers an authorized request through `respond` — at once, or for /api/frame.* once the
// full-quality frame exists (then from the frame loop's thread: `respond` must post).
void route_request(ServerContext& context, const HttpRequest& request, std::function<void(HttpResponse)> respond);

}  // namespace dtvr
