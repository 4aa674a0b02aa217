// One WebSocket of the viewer's page (/api/ws, protocol in docs/viewer.md): patches in,
// scenes, errors and frames out. Frames are never queued behind each other: a frame that
// arrives while an older one still waits to be written replaces it, so a slow page sees
// fewer frames, never stale ones. A malformed message gets an error message back; a
// broken WebSocket frame ends this connection only.
#pragma once
#include <deque>
#include <memory>
#include <string>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "host/view/server_context.h"

namespace dtvr {

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(boost::asio::ip::tcp::socket socket, ServerContext& context);
  void run(HttpRequest upgrade);

  void send_text(const nlohmann::json& message);
  void send_frame(const FramePtr& frame);

 private:
  struct Outgoing {
    std::string text;
    FramePtr frame;  // set: `text` is its meta, and its bytes follow as a binary message
    bool meta_written = false;
  };
  void on_accept(boost::beast::error_code ec);
  void read_message();
  void on_message(const std::string& text);
  void enqueue(Outgoing message);
  void write_front();
  void on_written(boost::beast::error_code ec);
  void end();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;  // front: being written
  bool writing_ = false;
  ServerContext& context_;
};

// Sends `message` to every open WebSocket (on the server's thread).
void send_to_all(ServerContext& context, const nlohmann::json& message);

}  // namespace dtvr
