#include "host/view/ws_session.h"

#include "host/core/error.h"
#include "host/view/view_message.h"

namespace dtvr {

namespace beast = boost::beast;
namespace websocket = beast::websocket;

namespace {

nlohmann::json error_message(const std::string& message) { return {{"type", "error"}, {"message", message}}; }

}  // namespace

WsSession::WsSession(boost::asio::ip::tcp::socket socket, ServerContext& context)
    : ws_(std::move(socket)), context_(context) {}

void WsSession::run(HttpRequest upgrade) {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.read_message_max(kMaxBodyBytes);
  ws_.async_accept(upgrade, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
}

void WsSession::on_accept(beast::error_code ec) {
  if (ec) return;
  context_.sockets.insert(shared_from_this());
  send_text({{"type", "scene"}, {"scene", context_.state.scene()}});
  if (FramePtr latest = context_.state.latest_frame()) send_frame(latest);
  read_message();
}

void WsSession::read_message() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) {
    if (ec) return self->end();  // closed, dropped, or a broken WebSocket frame
    const bool text = self->ws_.got_text();
    const std::string message = beast::buffers_to_string(self->buffer_.data());
    self->buffer_.consume(self->buffer_.size());
    if (text)
      self->on_message(message);
    else
      self->send_text(error_message("expected a text message (JSON)"));
    self->read_message();
  });
}

void WsSession::on_message(const std::string& text) {
  try {
    const PatchMessage p = parse_view_message(text);
    const nlohmann::json scene = context_.state.apply_patch(p.patch, p.interactive, p.t);
    send_to_all(context_, {{"type", "scene"}, {"scene", scene}});
  } catch (const Error& e) {
    send_text(error_message(e.what()));
  }
}

// As json_response: text from the peer that is not UTF-8 must not throw here.
void WsSession::send_text(const nlohmann::json& message) {
  enqueue({message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), nullptr});
}

void WsSession::send_frame(const FramePtr& frame) {
  // Drop a frame still waiting (not the one being written: its halves belong together).
  for (auto it = queue_.begin() + (writing_ ? 1 : 0); it != queue_.end();)
    it = it->frame ? queue_.erase(it) : it + 1;
  enqueue({frame->meta.dump(), frame});
}

void WsSession::enqueue(Outgoing message) {
  queue_.push_back(std::move(message));
  if (!writing_) write_front();
}

void WsSession::write_front() {
  writing_ = true;
  Outgoing& m = queue_.front();
  const bool binary = m.frame && m.meta_written;
  ws_.binary(binary);
  const std::string& payload = binary ? m.frame->bytes : m.text;
  const boost::asio::const_buffer bytes(payload.data(), payload.size());
  ws_.async_write(bytes, [self = shared_from_this()](beast::error_code ec, size_t) { self->on_written(ec); });
}

void WsSession::on_written(beast::error_code ec) {
  writing_ = false;
  if (ec) return end();
  Outgoing& m = queue_.front();
  if (m.frame && !m.meta_written) {
    m.meta_written = true;  // now its image
  } else {
    queue_.pop_front();
  }
  if (!queue_.empty()) write_front();
}

void WsSession::end() { context_.sockets.erase(shared_from_this()); }

void send_to_all(ServerContext& context, const nlohmann::json& message) {
  for (const std::shared_ptr<WsSession>& s : context.sockets) s->send_text(message);
}

}  // namespace dtvr
