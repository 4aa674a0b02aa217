// The viewer's HTTP routes (host/view/http_routes.h) on requests no page would send: every
// one gets exactly one answer with a JSON error, never an exception out of the handler.
#include <catch2/catch.hpp>

#include "host/io/scene_file.h"
#include "host/io/scene_json.h"
#include "host/view/http_routes.h"

using namespace dtvr;

namespace {

// Routes `request` against a view of the default scene; returns the one answer.
HttpResponse answer(HttpRequest request) {
  boost::asio::io_context io;
  VolumeCache volumes;
  ViewState state(scene_to_json(default_scene()), [](const nlohmann::json& current, const nlohmann::json& patch) {
    return patch_scene_json(current, patch, "/tmp");
  });
  ServerContext context{state, volumes, "a-token-of-sixteen", io, {}};
  std::vector<HttpResponse> answers;
  route_request(context, request, [&](HttpResponse r) { answers.push_back(std::move(r)); });
  REQUIRE(answers.size() == 1);
  return answers[0];
}

HttpRequest request(http::verb verb, const std::string& target, const std::string& body = "") {
  HttpRequest r{verb, target, 11};
  r.body() = body;
  r.prepare_payload();
  return r;
}

}  // namespace

// Found by fuzz_http (docs/reliability.md): the error naming a path with bytes that are
// not UTF-8 made nlohmann::json's dump throw type_error 316 out of route_request, which
// ended dtvr view's server thread.
TEST_CASE("a path that is not UTF-8 is answered with a JSON error", "[view][http_routes][fuzz]") {
  for (const auto verb : {http::verb::get, http::verb::post, http::verb::delete_}) {
    const HttpResponse r = answer(request(verb, "/api/sce\xff\xfe?token=x"));
    CHECK(int(r.result()) >= 400);
    CHECK(nlohmann::json::parse(r.body()).contains("error"));
  }
  CHECK(answer(request(http::verb::get, "/no-such-\xc3(.html")).result() == http::status::not_found);
}

// Found by fuzz_http: "GET ?a HTTP/1.1" has an empty path, and the page handler's
// path.substr(1) threw std::out_of_range out of route_request.
TEST_CASE("a request target without a path is a 404", "[view][http_routes][fuzz]") {
  for (const char* target : {"?a9", "", "*", "index.html"})
    CHECK(answer(request(http::verb::get, target)).result() == http::status::not_found);
}

// Found by fuzz_view_message: a scene patch nested 100000 levels deep overflowed the stack
// in the JSON library's recursive copy; POST /api/scene shares the depth limit.
TEST_CASE("a scene patch nested too deep is a 400", "[view][http_routes][fuzz]") {
  const int depth = 100000;
  std::string body;
  for (int i = 0; i < depth; ++i) body += R"({"a": )";
  body += "1" + std::string(depth, '}');
  const HttpResponse r = answer(request(http::verb::post, "/api/scene", body));
  CHECK(r.result() == http::status::bad_request);
  CHECK_THAT(r.body(), Catch::Contains("nested deeper than"));
}

// Found by fuzz_view_message (the same parser): "1e999" in a POSTed patch is a 400.
TEST_CASE("a scene patch with a number too large for a double is a 400", "[view][http_routes][fuzz]") {
  const HttpResponse r = answer(request(http::verb::post, "/api/scene", R"({"camera": {"height": 1e999}})"));
  CHECK(r.result() == http::status::bad_request);
  CHECK_THAT(r.body(), Catch::Contains("scene patch: invalid JSON"));
}
