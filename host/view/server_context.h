// What every connection of the viewer's server shares (host/view/view_server.h): the
// view, the token, the io_context all of its handlers run on, and the WebSocket
// sessions that frames are pushed to. Touched only on the server's thread, except where
// a comment says otherwise.
#pragma once
#include <memory>
#include <set>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/beast/http.hpp>

#include "host/view/view_state.h"
#include "host/view/volume_cache.h"

namespace dtvr {

namespace http = boost::beast::http;
using HttpRequest = http::request<http::string_body>;
using HttpResponse = http::response<http::string_body>;

// Bodies, request heads and WebSocket messages over this are refused (SPEC §7).
constexpr size_t kMaxBodyBytes = 1 << 20;
// A request's head (request line and headers) over this is refused.
constexpr unsigned kMaxHeadBytes = 16 * 1024;

class WsSession;

struct ServerContext {
  ViewState& state;
  VolumeCache& volumes;
  std::string token;
  boost::asio::io_context& io;
  std::set<std::shared_ptr<WsSession>> sockets;  // open WebSockets
};

}  // namespace dtvr
