// The viewer's WebSocket messages (host/view/view_message.h): what a patch message must
// hold, and that anything else is a dtvr::Error with the line the page is sent back.
#include <catch2/catch.hpp>

#include "host/core/error.h"
#include "host/view/view_message.h"

using namespace dtvr;

TEST_CASE("patch messages: patch, interactive and t", "[view][view_message]") {
  const PatchMessage m = parse_view_message(R"({"type": "patch", "patch": {"image": {"width": 64}},
                                                "interactive": true, "t": 12.5})");
  CHECK(m.patch == nlohmann::json{{"image", {{"width", 64}}}});
  CHECK(m.interactive);
  REQUIRE(m.t);
  CHECK(*m.t == 12.5);
  CHECK_FALSE(parse_view_message(R"({"type": "patch", "patch": {}, "t": null})").t);
  CHECK_THROWS_WITH(parse_view_message("{"), "message: invalid JSON");
  CHECK_THROWS_WITH(parse_view_message(R"({"type": "hello"})"), Catch::StartsWith("expected {\"type\": \"patch\""));
  CHECK_THROWS_WITH(parse_view_message(R"({"type": "patch", "patch": 3})"), Catch::Contains("must be a JSON object"));
  CHECK_THROWS_WITH(parse_view_message(R"({"type": "patch", "patch": {}, "t": "now"})"),
                    Catch::Contains("\"t\" must be a number"));
}

// Found by fuzz_view_message (docs/reliability.md): json::value("type", "") throws
// nlohmann's type_error when "type" is not a string, and that escaped the WebSocket
// handler and ended the server.
TEST_CASE("a message whose type is not a string is an error, not an exception of the JSON library",
          "[view][view_message][fuzz]") {
  for (const char* text : {R"({"type": 1})", R"({"type": null, "patch": {}})", R"({"type": ["patch"]})"})
    CHECK_THROWS_AS(parse_view_message(text), Error);
}

// Found by fuzz_view_message: a patch nested 100000 levels deep (600 KB, under the 1 MiB
// message limit) overflowed the stack in the JSON library's recursive copy and merge.
TEST_CASE("a message nested too deep is an error", "[view][view_message][fuzz]") {
  const int depth = 100000;
  std::string text = R"({"type": "patch", "patch": )";
  for (int i = 0; i < depth; ++i) text += R"({"a": )";
  text += "1" + std::string(depth, '}') + "}";
  CHECK_THROWS_WITH(parse_view_message(text), Catch::Contains("nested deeper than"));
}

// Found by fuzz_view_message: a number too large for a double ("1e999") is nlohmann's
// out_of_range, not parse_error, and escaped the WebSocket handler.
TEST_CASE("a message with a number too large for a double is invalid JSON", "[view][view_message][fuzz]") {
  CHECK_THROWS_WITH(parse_view_message(R"({"type": "patch", "patch": {"camera": {"height": 111111e1111}}})"),
                    "message: invalid JSON");
}
