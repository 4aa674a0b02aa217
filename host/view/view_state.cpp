#include "host/view/view_state.h"

#include <algorithm>
#include <utility>

namespace dtvr {

ViewState::ViewState(nlohmann::json scene, Validator validate)
    : validate_(std::move(validate)), scene_(std::move(scene)), last_good_scene_(scene_),
      last_input_(ViewClock::now()) {}

nlohmann::json ViewState::scene() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return scene_;
}

nlohmann::json ViewState::apply_patch(const nlohmann::json& patch, bool interactive, std::optional<double> t) {
  nlohmann::json current = scene();
  // Validation may load a volume: it runs without the lock so that the frame loop goes on.
  nlohmann::json next = validate_(current, patch);
  std::lock_guard<std::mutex> lock(mutex_);
  if (next != scene_) {
    scene_ = next;
    ++version_;
  }
  interactive_ = interactive;
  t_ = t;
  last_input_ = ViewClock::now();
  changed_.notify_all();
  return scene_;
}

void ViewState::when_full_frame(FrameListener done) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (failed_ || quit_) {
    lock.unlock();
    done(nullptr);
    return;
  }
  if (last_full_frame_ && last_full_frame_->version == version_) {
    const FramePtr frame = last_full_frame_;
    lock.unlock();
    done(frame);
    return;
  }
  waiters_.push_back({version_, std::move(done)});
  changed_.notify_all();
}

void ViewState::on_frame(FrameListener listener) {
  std::lock_guard<std::mutex> lock(mutex_);
  frame_listeners_.push_back(std::move(listener));
}

void ViewState::on_fatal(std::function<void(const std::string&)> listener) {
  std::lock_guard<std::mutex> lock(mutex_);
  fatal_listeners_.push_back(std::move(listener));
}

void ViewState::on_error(std::function<void(const std::string&)> listener) {
  std::lock_guard<std::mutex> lock(mutex_);
  error_listeners_.push_back(std::move(listener));
}

FramePtr ViewState::latest_frame() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_frame_;
}

nlohmann::json ViewState::info() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return info_;
}

void ViewState::set_info(nlohmann::json info) {
  std::lock_guard<std::mutex> lock(mutex_);
  info_ = std::move(info);
}

void ViewState::request_quit() {
  std::lock_guard<std::mutex> lock(mutex_);
  quit_ = true;
  changed_.notify_all();
}

bool ViewState::quitting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return quit_;
}

// Full quality is due when the newest version has none yet and the user has let go
// (or held still for `settle`), or when a request waits for it.
bool ViewState::full_frame_due(ViewClock::time_point now, ViewClock::duration settle) const {
  if (last_full_ >= version_) return false;
  if (!waiters_.empty() && !interactive_) return true;
  return !interactive_ || now - last_input_ >= settle;
}

void ViewState::take_work(bool full, FrameWork& work) {
  work.scene = scene_;
  work.version = version_;
  work.full = full;
  work.t = t_;
}

ViewState::Next ViewState::wait_for_work(ViewClock::duration idle, ViewClock::duration settle, FrameWork& work) {
  std::unique_lock<std::mutex> lock(mutex_);
  const ViewClock::time_point give_up = ViewClock::now() + idle;
  for (;;) {
    if (quit_) return Next::Quit;
    const ViewClock::time_point now = ViewClock::now();
    if (full_frame_due(now, settle)) {
      take_work(true, work);
      return Next::Frame;
    }
    if (last_rendered_ < version_) {
      take_work(false, work);
      return Next::Frame;
    }
    if (now >= give_up) return Next::Idle;
    // Wake for the settle deadline of an interaction that stopped without a release.
    ViewClock::time_point wake = give_up;
    if (interactive_ && last_full_ < version_) wake = std::min(wake, last_input_ + settle);
    changed_.wait_until(lock, wake);
  }
}

void ViewState::publish(const FramePtr& frame) {
  std::vector<FrameListener> listeners, done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_rendered_ = std::max(last_rendered_, frame->version);
    latest_frame_ = frame;
    if (frame->version == version_) last_good_scene_ = scene_;
    if (frame->full) {
      last_full_ = std::max(last_full_, frame->version);
      last_full_frame_ = frame;
      // Everyone who asked for this version or an older one gets this frame.
      const auto served = std::stable_partition(waiters_.begin(), waiters_.end(),
                                                [&](const Waiter& w) { return w.version > frame->version; });
      for (auto it = served; it != waiters_.end(); ++it) done.push_back(std::move(it->done));
      waiters_.erase(served, waiters_.end());
    }
    listeners = frame_listeners_;
  }
  for (const FrameListener& l : listeners) l(frame);
  for (const FrameListener& d : done) d(frame);
}

void ViewState::reject(uint64_t version, const std::string& message) {
  std::vector<std::function<void(const std::string&)>> listeners;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (version == version_) {
      scene_ = last_good_scene_;
      ++version_;
    }
    last_rendered_ = std::max(last_rendered_, version);
    listeners = error_listeners_;
    changed_.notify_all();
  }
  for (const auto& l : listeners) l(message);
}

void ViewState::fail(const std::string& message) {
  std::vector<std::function<void(const std::string&)>> listeners;
  std::vector<Waiter> waiters;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    failed_ = true;
    listeners = fatal_listeners_;
    waiters.swap(waiters_);
  }
  for (const auto& l : listeners) l(message);
  for (Waiter& w : waiters) w.done(nullptr);
}

}  // namespace dtvr
