#include "host/view/view_server.h"

#include <thread>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>

#include "host/core/error.h"
#include "host/view/http_session.h"
#include "host/view/server_context.h"
#include "host/view/ws_session.h"

namespace dtvr {

namespace net = boost::asio;
using tcp = net::ip::tcp;

struct ViewServer::Impl {
  ServerConfig config;
  net::io_context io{1};
  tcp::acceptor acceptor{io};
  net::signal_set signals{io, SIGINT, SIGTERM};
  ServerContext context;
  std::thread thread;

  Impl(ViewState& state, VolumeCache& volumes, ServerConfig c)
      : config(std::move(c)), context{state, volumes, config.token, io, {}} {}

  void listen();
  void accept();
  void forward_view_events();
};

void ViewServer::Impl::listen() {
  const std::string where = config.bind + ":" + std::to_string(config.port);
  boost::system::error_code ec;
  const net::ip::address address = net::ip::make_address(config.bind, ec);
  if (ec) throw Error("--bind " + config.bind + ": not an IP address");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(config.port));
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw Error("cannot listen on " + where + ": " + ec.message());
}

void ViewServer::Impl::accept() {
  acceptor.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
    if (!acceptor.is_open()) return;
    if (!ec) std::make_shared<HttpSession>(std::move(socket), context)->run();
    accept();  // a failed accept (out of descriptors, say) does not stop the server
  });
}

// The view's events come from the frame loop's thread; they are handled on this one.
void ViewServer::Impl::forward_view_events() {
  ServerContext* c = &context;
  context.state.on_frame([this, c](const FramePtr& frame) {
    net::post(io, [c, frame] {
      for (const std::shared_ptr<WsSession>& s : c->sockets) s->send_frame(frame);
    });
  });
  context.state.on_error([this, c](const std::string& message) {
    net::post(io, [c, message] {
      send_to_all(*c, {{"type", "error"}, {"message", message}});
      send_to_all(*c, {{"type", "scene"}, {"scene", c->state.scene()}});
    });
  });
  context.state.on_fatal([this, c](const std::string& message) {
    net::post(io, [c, message] { send_to_all(*c, {{"type", "fatal"}, {"message", message}}); });
  });
}

ViewServer::ViewServer(ViewState& state, VolumeCache& volumes, ServerConfig config)
    : impl_(std::make_unique<Impl>(state, volumes, std::move(config))) {}

ViewServer::~ViewServer() { stop(); }

void ViewServer::start() {
  impl_->listen();
  impl_->forward_view_events();
  impl_->signals.async_wait([this](boost::system::error_code ec, int) {
    if (!ec) impl_->context.state.request_quit();
  });
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

int ViewServer::port() const { return impl_->acceptor.local_endpoint().port(); }

std::string ViewServer::url() const {
  return "http://" + impl_->config.bind + ":" + std::to_string(port()) + "/?token=" + impl_->config.token;
}

void ViewServer::stop() {
  if (!impl_->thread.joinable()) return;
  net::post(impl_->io, [this] {
    boost::system::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->signals.cancel(ignored);
    impl_->io.stop();
  });
  impl_->thread.join();
  impl_->context.sockets.clear();
}

}  // namespace dtvr
