// The viewer's token and request parsing (host/view/token.h, host/view/http_routes.h).
#include <catch2/catch.hpp>

#include <set>

#include "host/core/error.h"
#include "host/view/http_routes.h"
#include "host/view/token.h"

using namespace dtvr;

TEST_CASE("random tokens are 128 bits of hex and differ", "[view][token]") {
  std::set<std::string> seen;
  for (int i = 0; i < 50; ++i) {
    const std::string t = random_token();
    CHECK(t.size() == 32);
    CHECK(t.find_first_not_of("0123456789abcdef") == std::string::npos);
    seen.insert(t);
  }
  CHECK(seen.size() == 50);
}

TEST_CASE("tokens compare whole, and a given token must be URL-safe", "[view][token]") {
  CHECK(same_token("0123456789abcdef", "0123456789abcdef"));
  CHECK_FALSE(same_token("0123456789abcdeF", "0123456789abcdef"));
  CHECK_FALSE(same_token("0123456789abcde", "0123456789abcdef"));
  CHECK_FALSE(same_token("", ""));
  CHECK_NOTHROW(check_token("a-token_with.sixteen~chars", "--token"));
  CHECK_THROWS_WITH(check_token("short", "--token"), Catch::StartsWith("--token: expected 16 to 256"));
  CHECK_THROWS_AS(check_token("has a space in it!!", "DTVR_VIEW_TOKEN"), Error);
}

TEST_CASE("the token is read from the query or a bearer header", "[view][token]") {
  const std::string token = "0123456789abcdef0123456789abcdef";
  HttpRequest r{http::verb::get, "/api/scene?x=1&token=" + token, 11};
  CHECK(target_path(std::string(r.target())) == "/api/scene");
  CHECK(query_value(std::string(r.target()), "x") == "1");
  CHECK(authorized(r, token));
  r.target("/api/scene?token=wrong");
  CHECK_FALSE(authorized(r, token));
  r.set(http::field::authorization, "Bearer " + token);
  CHECK(authorized(r, token));
  r.set(http::field::authorization, "Basic " + token);
  CHECK_FALSE(authorized(r, token));
}
