// `dtvr view` (SPEC §7): the display node in a browser. Rank 0 (or the only process)
// serves the page and the API (host/view/view_server.h) and drives the frames
// (host/view/frame_loop.h); every other rank follows and renders its bricks of each
// frame, as `dtvr render` does. The command line takes every option of render.
#pragma once
#include <vector>

#include "host/cli/job.h"
#include "host/cli/options.h"

namespace dtvr {

// --port, --bind, --token, --fps (the options view adds to render's).
const std::vector<OptionSpec>& view_options();
int run_view(int argc, char** argv, Session& session);

}  // namespace dtvr
