// Fuzz target: the viewer's HTTP requests. The bytes go to Beast's request parser with
// the server's limits (server_context.h), as http_session.cpp reads them; a request that
// parses is checked for the token (authorized: ?token= and the Authorization header)
// and, when it is not a /api/frame.* request (those wait for the frame loop), routed to
// its handler against a fresh view of the default scene. Every request must be answered
// once, with a status (unauthorized ones too, which the server would refuse
// first), and nothing may throw but what the handlers catch themselves.
#include <cstdint>
#include <cstdlib>
#include <string>

#include <boost/beast/http.hpp>

#include "host/core/error.h"
#include "host/io/scene_file.h"
#include "host/io/scene_json.h"
#include "host/view/http_routes.h"

namespace http = boost::beast::http;

namespace {

const std::string kToken = "fuzz-token-0123456789";

// Frames need a frame loop; /api/info waits for one unless the view already knows it.
bool waits_for_frame_loop(const std::string& path) { return path.rfind("/api/frame.", 0) == 0; }

void route(const dtvr::HttpRequest& request) {
  static boost::asio::io_context io;
  static dtvr::VolumeCache volumes;
  // The scene file's own rules only: a patch that names another volume is not loaded
  // here (a procedural volume may be up to 2^30 voxels), /api/histogram's is the default's.
  dtvr::ViewState state(dtvr::scene_to_json(dtvr::default_scene()),
                        [](const nlohmann::json& current, const nlohmann::json& patch) {
                          return dtvr::patch_scene_json(current, patch, "/tmp");
                        });
  state.set_info({{"bricks", 1}});
  dtvr::ServerContext context{state, volumes, kToken, io, {}};
  int answers = 0;
  dtvr::route_request(context, request, [&](dtvr::HttpResponse response) {
    ++answers;
    if (response.result_int() < 200 || response.result_int() > 599) std::abort();
  });
  if (answers != 1) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  http::request_parser<http::string_body> parser;
  parser.body_limit(dtvr::kMaxBodyBytes);
  parser.header_limit(dtvr::kMaxHeadBytes);
  boost::beast::error_code ec;
  parser.put(boost::asio::buffer(data, size), ec);
  if (!ec && !parser.is_done()) parser.put_eof(ec);
  if (ec || !parser.is_done()) return 0;
  const dtvr::HttpRequest request = parser.release();
  const std::string target(request.target());
  dtvr::query_value(target, "token");
  dtvr::query_value(target, "");
  dtvr::authorized(request, kToken);
  if (!waits_for_frame_loop(dtvr::target_path(target))) route(request);
  return 0;
}
