// The view state of `dtvr view` (host/view/view_state.h): patches are coalesced to the
// newest version, interactive input gets reduced frames and release the full one,
// requests for the still frame wait for it, and a scene that fails to render is undone.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "host/core/error.h"
#include "host/view/view_state.h"

using namespace dtvr;
using namespace std::chrono_literals;

namespace {

// A validator that merges like RFC 7386 and refuses {"bad": ...}.
ViewState make_state() {
  return ViewState({{"n", 0}}, [](const nlohmann::json& current, const nlohmann::json& patch) {
    if (patch.contains("bad")) throw Error("bad: refused");
    nlohmann::json next = current;
    next.merge_patch(patch);
    return next;
  });
}

FramePtr frame_of(const FrameWork& work, uint64_t number) {
  auto f = std::make_shared<ViewFrame>();
  f->number = number;
  f->version = work.version;
  f->full = work.full;
  return f;
}

// The state once its first (full) frame is out: what a page sees after it connects.
void render_first_frame(ViewState& state) {
  FrameWork work;
  state.wait_for_work(10ms, 250ms, work);
  state.publish(frame_of(work, 1));
}

}  // namespace

TEST_CASE("the first work is a full frame of the initial scene", "[view]") {
  ViewState state = make_state();
  FrameWork work;
  REQUIRE(state.wait_for_work(10ms, 250ms, work) == ViewState::Next::Frame);
  CHECK(work.full);
  CHECK(work.scene["n"] == 0);
  state.publish(frame_of(work, 1));
  CHECK(state.wait_for_work(10ms, 250ms, work) == ViewState::Next::Idle);
}

TEST_CASE("drag patches coalesce: only the newest version is rendered, reduced", "[view]") {
  ViewState state = make_state();
  FrameWork work;
  render_first_frame(state);
  for (int i = 1; i <= 5; ++i) state.apply_patch({{"n", i}}, true, double(i));
  REQUIRE(state.wait_for_work(10ms, 10s, work) == ViewState::Next::Frame);
  CHECK_FALSE(work.full);
  CHECK(work.scene["n"] == 5);
  REQUIRE(work.t);
  CHECK(*work.t == 5.0);
  state.publish(frame_of(work, 2));
  // Still dragging, nothing new: no frame until the settle time has passed.
  CHECK(state.wait_for_work(10ms, 10s, work) == ViewState::Next::Idle);
}

TEST_CASE("releasing the drag asks for the full frame, and so does holding still", "[view]") {
  ViewState state = make_state();
  FrameWork work;
  render_first_frame(state);
  state.apply_patch({{"n", 1}}, true, std::nullopt);
  state.wait_for_work(10ms, 10s, work);
  state.publish(frame_of(work, 2));
  SECTION("release") {
    state.apply_patch(nlohmann::json::object(), false, std::nullopt);
    REQUIRE(state.wait_for_work(10ms, 10s, work) == ViewState::Next::Frame);
    CHECK(work.full);
  }
  SECTION("hold still past the settle time") {
    const auto t0 = std::chrono::steady_clock::now();
    REQUIRE(state.wait_for_work(2s, 50ms, work) == ViewState::Next::Frame);
    CHECK(work.full);
    CHECK(std::chrono::steady_clock::now() - t0 >= 40ms);
  }
}

TEST_CASE("a request for the still frame waits for the full frame of its version", "[view]") {
  ViewState state = make_state();
  FrameWork work;
  render_first_frame(state);
  state.apply_patch({{"n", 7}}, false, std::nullopt);
  FramePtr got;
  state.when_full_frame([&](const FramePtr& f) { got = f; });
  CHECK_FALSE(got);
  REQUIRE(state.wait_for_work(10ms, 250ms, work) == ViewState::Next::Frame);
  state.publish(frame_of(work, 2));
  REQUIRE(got);
  CHECK(got->number == 2);
  CHECK(got->version == work.version);
  // Asked again with nothing changed: answered at once with the same frame.
  FramePtr again;
  state.when_full_frame([&](const FramePtr& f) { again = f; });
  CHECK(again == got);
}

TEST_CASE("a bad patch changes nothing, and a scene that fails to render is undone", "[view]") {
  ViewState state = make_state();
  FrameWork work;
  render_first_frame(state);
  CHECK_THROWS_WITH(state.apply_patch({{"bad", 1}}, false, std::nullopt), "bad: refused");
  CHECK(state.scene()["n"] == 0);
  std::string heard;
  state.on_error([&](const std::string& m) { heard = m; });
  state.apply_patch({{"n", 3}}, false, std::nullopt);
  state.wait_for_work(10ms, 250ms, work);
  state.reject(work.version, "cannot render");
  CHECK(heard == "cannot render");
  CHECK(state.scene()["n"] == 0);
}

TEST_CASE("a failure answers the waiters with nothing, and quit wakes the frame loop", "[view]") {
  ViewState state = make_state();
  FrameWork work;
  render_first_frame(state);
  state.apply_patch({{"n", 1}}, true, std::nullopt);
  bool answered = false;
  state.when_full_frame([&](const FramePtr& f) { answered = !f; });
  std::string fatal;
  state.on_fatal([&](const std::string& m) { fatal = m; });
  state.fail("rank 2 died");
  CHECK(answered);
  CHECK(fatal == "rank 2 died");

  ViewState idle = make_state();
  render_first_frame(idle);
  std::thread quitter([&] {
    std::this_thread::sleep_for(20ms);
    idle.request_quit();
  });
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(idle.wait_for_work(10s, 10s, work) == ViewState::Next::Quit);
  CHECK(std::chrono::steady_clock::now() - t0 < 5s);
  quitter.join();
}
