#include "host/cli/view_command.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "host/cli/render_options.h"
#include "comm/collectives.h"
#include "host/core/error.h"
#include "host/core/histogram.h"
#include "host/io/scene_json.h"
#include "host/view/frame_loop.h"
#include "host/view/scene_validator.h"
#include "host/view/token.h"
#include "host/view/view_server.h"

namespace dtvr {

namespace {

constexpr double kDefaultFrameRate = 10.0;
constexpr int kHistogramTag = (1 << 30) + 12;  // beside job.cpp's set-up tags (+10, +11)
// After a failure the page is told why; this gives the message time to leave.
constexpr auto kFatalMessageGrace = std::chrono::milliseconds(500);

OptionValues parse_view_options(int argc, char** argv) {
  static const std::vector<OptionSpec> all = concat(concat({scene_option()}, render_options()), view_options());
  return parse_options(all, arguments(argc, argv, 2), "dtvr");
}

// The token of SPEC §7: --token, else DTVR_VIEW_TOKEN, else 128 random bits.
std::string view_token(const OptionValues& o) {
  if (o.has("--token")) {
    const std::string token = o.get<std::string>("--token", "");
    check_token(token, "--token");
    return token;
  }
  if (const char* env = std::getenv("DTVR_VIEW_TOKEN")) {
    check_token(env, "DTVR_VIEW_TOKEN");
    return env;
  }
  return random_token();
}

// Rank 0: serve until the page's user (or a signal) ends the view.
void serve(Job& job, VolumeCache& volumes, FrameLoop& loop, const ServerConfig& config, Session& session) {
  ViewState state(scene_to_json(job.scene), make_scene_validator(volumes, job.options));
  ViewServer server(state, volumes, config);
  std::string error;
  try {
    server.start();
  } catch (const Error& e) {
    error = e.what();
  }
  agree_on_setup(session, error);
  session.rendering = true;
  std::printf("dtvr view: %s\n", server.url().c_str());
  std::fflush(stdout);
  try {
    loop.drive(state);
  } catch (...) {
    std::this_thread::sleep_for(kFatalMessageGrace);
    server.stop();
    throw;
  }
  server.stop();
}

// The histogram of the job's volume, counted by every rank over its own z slabs (its
// share of the voxels, read from the file where the volume was left there) and summed,
// rather than by rank 0 over the whole volume (issue #13). A rank that fails to read
// fails the set-up of all before anyone waits for its counts.
std::vector<uint64_t> reduce_histogram(const Volume& volume, Session& session) {
  const int rank = session.rank, ranks = session.ranks ? session.ranks->size() : 1;
  const int z0 = int(int64_t(rank) * volume.dims.z / ranks), z1 = int(int64_t(rank + 1) * volume.dims.z / ranks);
  std::vector<uint64_t> mine;
  std::string error;
  try {
    mine = tf_histogram(volume, kHistogramBins, z0, z1);
  } catch (const Error& e) {
    error = e.what();
  }
  agree_on_setup(session, error);
  std::vector<uint64_t> sum(size_t(kHistogramBins), 0);
  for (const std::vector<uint64_t>& part : allgather_values(session.ranks.get(), mine, kHistogramTag))
    for (size_t b = 0; b < sum.size() && b < part.size(); ++b) sum[b] += part[b];
  return sum;
}

}  // namespace

const std::vector<OptionSpec>& view_options() {
  static const std::vector<OptionSpec> specs = {
      {"--port", "P", read::integer(0, 65535), "", "port to serve on (default 8080; 0: a free one)"},
      {"--bind", "ADDR", read::text(), "", "address to serve on (default 127.0.0.1: this machine only)"},
      {"--token", "T", read::text(), "",
       "the access token (default: DTVR_VIEW_TOKEN, else 128\nrandom bits); 16-256 URL-safe characters"},
      {"--fps", "F", read::number_between(0, 1000), "",
       "frames per second to hold while dragging (default 10):\nthe quality drops as far as that needs"},
  };
  return specs;
}

int run_view(int argc, char** argv, Session& session) {
  const OptionValues o = parse_view_options(argc, argv);
  ServerConfig config;
  config.bind = o.get<std::string>("--bind", config.bind);
  config.port = o.get<int>("--port", config.port);
  config.token = view_token(o);  // on every rank, so that a bad one fails them all alike
  Job job = load_job(o, session);
  if (job.options.method == Method::Reference) throw Error("--method reference is too slow to view; use render");
  job.options.distributed.brick.count_samples = true;  // the page shows samples per frame
  VolumeCache volumes;
  std::vector<uint64_t> histogram = reduce_histogram(job.volume, session);
  volumes.put(scene_to_json(job.scene).at("volume").dump(), std::make_shared<const Volume>(std::move(job.volume)),
              std::move(histogram));
  FrameLoop loop(job.options, volumes, o.get<double>("--fps", kDefaultFrameRate));
  if (session.rank == 0) {
    serve(job, volumes, loop, config, session);
    return 0;
  }
  agree_on_setup(session, "");
  session.rendering = true;
  // Rank 0 ends the view and tells the others; a signal mpirun forwards must not kill
  // them first (rank 0 would then report them as dead).
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, SIG_IGN);
  loop.follow();
  return 0;
}

}  // namespace dtvr
