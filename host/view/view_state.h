// What `dtvr view` shares between its server thread (requests, WebSocket messages) and
// the frame loop on the main thread (the only thread that renders and talks MPI): the
// current scene with a version that every accepted patch bumps, whether the user is
// dragging, the frames published, and who waits for which frame.
//
// Input is coalesced here: a patch replaces the scene at once, and the frame loop always
// takes the newest version, so frames for states the user has already left are never
// rendered (SPEC §7, issue #12 "never queue stale frames").
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "host/core/image.h"

namespace dtvr {

using ViewClock = std::chrono::steady_clock;

// One rendered frame as the server hands it out.
struct ViewFrame {
  uint64_t number = 0;   // frames rendered so far (X-Dtvr-Frame)
  uint64_t version = 0;  // the scene version it shows
  bool full = false;     // full quality (else an interactive, reduced frame)
  std::string format;    // "jpeg" or "png": the bytes sent on the WebSocket
  std::string bytes;
  nlohmann::json meta;   // the {"type": "frame", ...} message
  Image image;           // full frames: the float image, for /api/frame.png|.jpg|.exr
  glm::dvec4 background{0, 0, 0, 1};
};
using FramePtr = std::shared_ptr<const ViewFrame>;

// What the frame loop is to render next.
struct FrameWork {
  nlohmann::json scene;  // the scene file (canonical, volume paths absolute)
  uint64_t version = 0;
  bool full = false;
  std::optional<double> t;  // the page's timestamp of the newest patch in this state
};

class ViewState {
 public:
  // Checks a merge patch against the current scene and returns the new scene file;
  // throws dtvr::Error with the one-line message (SPEC §5) when it is invalid.
  using Validator = std::function<nlohmann::json(const nlohmann::json& current, const nlohmann::json& patch)>;
  using FrameListener = std::function<void(const FramePtr&)>;

  ViewState(nlohmann::json scene, Validator validate);

  // --- the server's side ---
  nlohmann::json scene() const;
  // Merges `patch` (RFC 7386) into the scene; interactive: the user is still dragging,
  // so a reduced frame will do. Returns the new scene; throws dtvr::Error, changing nothing.
  nlohmann::json apply_patch(const nlohmann::json& patch, bool interactive, std::optional<double> t);
  // `done` is called (from the frame loop's thread) with the first full-quality frame of
  // the scene as it is now, or with nullptr if the view ends first.
  void when_full_frame(FrameListener done);
  // Called with every frame published, from the frame loop's thread.
  void on_frame(FrameListener listener);
  // Called once when the view fails for good (a rank died, a device failed).
  void on_fatal(std::function<void(const std::string&)> listener);
  // Scene errors found while rendering (single process): the page shows the line.
  void on_error(std::function<void(const std::string&)> listener);
  // The newest frame published (for a page that connects while nothing changes), or null.
  FramePtr latest_frame() const;
  nlohmann::json info() const;
  void set_info(nlohmann::json info);
  void request_quit();
  bool quitting() const;

  // --- the frame loop's side ---
  enum class Next { Frame, Idle, Quit };
  // Waits at most `idle` for something to render: the newest scene version (reduced
  // while the user drags), or the full-quality frame once input has been still for
  // `settle`. Idle: nothing to do yet (the loop keeps the other ranks alive).
  Next wait_for_work(ViewClock::duration idle, ViewClock::duration settle, FrameWork& work);
  void publish(const FramePtr& frame);
  // A version that could not be rendered (an error of the scene, not of the machine):
  // the scene goes back to the last one that rendered, and the page gets `message`.
  void reject(uint64_t version, const std::string& message);
  // The view cannot go on: listeners hear `message`, waiters get nullptr.
  void fail(const std::string& message);

 private:
  bool full_frame_due(ViewClock::time_point now, ViewClock::duration settle) const;
  void take_work(bool full, FrameWork& work);

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  Validator validate_;
  nlohmann::json scene_, last_good_scene_, info_;
  uint64_t version_ = 1, last_rendered_ = 0, last_full_ = 0;
  bool interactive_ = false, quit_ = false, failed_ = false;
  std::optional<double> t_;
  ViewClock::time_point last_input_;
  struct Waiter {
    uint64_t version;
    FrameListener done;
  };
  std::vector<Waiter> waiters_;
  FramePtr last_full_frame_, latest_frame_;
  std::vector<FrameListener> frame_listeners_;
  std::vector<std::function<void(const std::string&)>> fatal_listeners_, error_listeners_;
};

}  // namespace dtvr
