// The server of `dtvr view` (SPEC §7): HTTP and WebSocket on one port, with
// Boost.Beast (libboost-dev). Beast was chosen over websocketpp because it is part of
// Boost, which Debian keeps current, it parses HTTP and WebSocket framing for us (body
// limits, malformed requests, control frames) and it works with plain Asio, so the whole
// server is one io_context on one thread. That thread only reads and answers requests;
// rendering and MPI stay on the frame loop's thread (host/view/frame_loop.h), and the two
// meet in the view state (host/view/view_state.h).
#pragma once
#include <memory>
#include <string>

#include "host/view/view_state.h"
#include "host/view/volume_cache.h"

namespace dtvr {

struct ServerConfig {
  std::string bind = "127.0.0.1";
  int port = 8080;  // 0: a free port
  std::string token;
};

class ViewServer {
 public:
  ViewServer(ViewState& state, VolumeCache& volumes, ServerConfig config);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Listens (throws dtvr::Error "cannot listen on ADDR:PORT: why") and serves on a thread
  // of its own until stop(). SIGINT and SIGTERM ask the view to quit.
  void start();
  // The port it listens on (the one picked for --port 0).
  int port() const;
  // "http://ADDR:PORT/?token=TOKEN"
  std::string url() const;
  // Closes every connection and joins the server thread.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dtvr
