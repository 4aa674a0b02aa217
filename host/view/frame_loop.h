// The frames of `dtvr view`, on every rank. Rank 0 drives: it takes the newest work from
// the view state (host/view/view_state.h), picks the quality (reduced while the user
// drags, host/view/quality_ladder.h), and sends every other rank the command of the
// frame — the scene file to render — before all of them render it together, exactly as
// `dtvr render` would that scene. The other ranks follow: they wait for commands and
// render what they are told. When there is nothing to render rank 0 still sends an
// idle command every second, so that a follower's wait (bounded by the communicator's
// timeout, like every wait in dtvr) never runs out while the user looks at a still frame.
//
// MPI is called from this loop's thread only (the server thread never renders or
// communicates), as MPI_THREAD_SERIALIZED requires.
#pragma once
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "host/methods/render.h"
#include "host/view/quality_ladder.h"
#include "host/view/view_state.h"
#include "host/view/volume_cache.h"

namespace dtvr {

class FrameLoop {
 public:
  // frame_rate: the frames per second to hold while the user drags.
  FrameLoop(const RenderOptions& options, VolumeCache& volumes, double frame_rate);
  ~FrameLoop();

  // Rank 0 (or the only process): renders what `state` asks for until it quits.
  // A scene that cannot be rendered in one process is rejected back to the page; under
  // MPI, and for failures of the machine, the state fails and this throws dtvr::Error.
  void drive(ViewState& state);
  // Every other rank: renders what rank 0 sends until it says quit.
  void follow();

 private:
  struct Rendered;
  struct RendererSlot;
  nlohmann::json command_for(const FrameWork& work, int& level);
  Rendered render_command(const nlohmann::json& command);
  Image render_scene(Scene& scene, const std::shared_ptr<const Volume>& volume, const std::string& key,
                     nlohmann::json& stats);
  void send_to_followers(const nlohmann::json& command);
  nlohmann::json receive_from_driver();
  void run_frame(ViewState& state, const FrameWork& work);
  FramePtr make_frame(const FrameWork& work, const Rendered& rendered, int level, double seconds);
  void describe(ViewState& state, const Volume& volume) const;

  RenderOptions options_;
  VolumeCache& volumes_;
  double frame_rate_;
  QualityLadder ladder_;
  std::unique_ptr<RendererSlot> slot_;
  uint64_t frames_ = 0;
};

}  // namespace dtvr
