// One HTTP connection of the viewer's server: reads requests (head and body capped at
// kMaxBodyBytes), refuses those without the token, hands WebSocket upgrades of /api/ws
// to a WsSession and the rest to the routes (host/view/http_routes.h). Keep-alive
// connections read the next request once the answer is written.
#pragma once
#include <memory>
#include <optional>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>

#include "host/view/server_context.h"

namespace dtvr {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(boost::asio::ip::tcp::socket socket, ServerContext& context);
  void run();

 private:
  void read_request();
  void on_read(boost::beast::error_code ec);
  void answer(const HttpRequest& request);
  void upgrade(HttpRequest request);
  void write(HttpResponse response);
  void close();

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  ServerContext& context_;
};

}  // namespace dtvr
