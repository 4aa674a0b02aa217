// What every command of dtvr loads before it renders, alike on every rank: the process's
// place among MPI ranks, and the job — scene (with the command line's overrides), volume
// and render options. Setup failures are agreed on by all ranks, so that rank 0 prints
// the one error line and every rank exits alike (SPEC §5).
#pragma once
#include <memory>
#include <string>

#include "comm/communicator.h"
#include "host/cli/options.h"
#include "host/core/scene.h"
#include "host/core/volume.h"
#include "host/methods/render.h"

namespace dtvr {

// The process's place among MPI ranks (none when not launched by mpirun).
struct Session {
  std::unique_ptr<Communicator> ranks;
  int rank = 0;
  bool rendering = false;  // past the setup every rank agreed on
};

// Every rank reports whether its setup worked (my_error empty: it did); if any failed,
// every rank throws the first failure's message.
void agree_on_setup(Session& session, const std::string& my_error);

// --scene S.json: every command that renders takes it.
OptionSpec scene_option();

struct Job {
  Scene scene;
  Volume volume;
  RenderOptions options;
};

// Scene (--scene or the embedded default), overrides, render options and volume, shared
// by render, orbit and view. Throws dtvr::Error on every rank if any rank failed.
Job load_job(const OptionValues& values, Session& session);

}  // namespace dtvr
