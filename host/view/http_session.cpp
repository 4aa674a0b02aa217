#include "host/view/http_session.h"

#include <chrono>

#include <boost/beast/websocket.hpp>

#include "host/view/http_routes.h"
#include "host/view/ws_session.h"

namespace dtvr {

namespace beast = boost::beast;

namespace {
// A client that opens a connection and sends nothing is dropped after this.
constexpr auto kReadTimeout = std::chrono::seconds(30);
}  // namespace

HttpSession::HttpSession(boost::asio::ip::tcp::socket socket, ServerContext& context)
    : stream_(std::move(socket)), context_(context) {}

void HttpSession::run() { read_request(); }

void HttpSession::read_request() {
  parser_.emplace();
  parser_->body_limit(kMaxBodyBytes);
  parser_->header_limit(kMaxHeadBytes);
  stream_.expires_after(kReadTimeout);
  http::async_read(stream_, buffer_, *parser_,
                   [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
}

void HttpSession::on_read(beast::error_code ec) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout) return close();
  HttpRequest bare;
  bare.version(11);
  bare.keep_alive(false);
  if (ec == http::error::body_limit)
    return write(error_response(bare, http::status::payload_too_large, "request body over 1 MiB"));
  if (ec == http::error::header_limit)
    return write(error_response(bare, http::status::request_header_fields_too_large, "request head over 16 KiB"));
  if (ec) return write(error_response(bare, http::status::bad_request, "malformed request: " + ec.message()));
  HttpRequest request = parser_->release();
  if (!authorized(request, context_.token))
    return write(error_response(request, http::status::unauthorized, "missing or wrong token"));
  if (beast::websocket::is_upgrade(request)) return upgrade(std::move(request));
  answer(request);
}

void HttpSession::answer(const HttpRequest& request) {
  route_request(context_, request, [self = shared_from_this()](HttpResponse response) {
    self->write(std::move(response));
  });
}

void HttpSession::upgrade(HttpRequest request) {
  if (target_path(std::string(request.target())) != "/api/ws")
    return write(error_response(request, http::status::not_found, "WebSocket only at /api/ws"));
  stream_.expires_never();  // the WebSocket keeps its own timeouts
  std::make_shared<WsSession>(stream_.release_socket(), context_)->run(std::move(request));
}

void HttpSession::write(HttpResponse response) {
  auto shared = std::make_shared<HttpResponse>(std::move(response));
  http::async_write(stream_, *shared, [self = shared_from_this(), shared](beast::error_code ec, size_t) {
    if (ec || !shared->keep_alive()) return self->close();
    self->read_request();
  });
}

void HttpSession::close() {
  beast::error_code ignored;
  stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ignored);
}

}  // namespace dtvr
