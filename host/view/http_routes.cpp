#include "host/view/http_routes.h"

#include <boost/asio/post.hpp>

#include "host/core/error.h"
#include "host/io/image_encode.h"
#include "host/io/scene_file.h"
#include "host/view/network_json.h"
#include "host/view/page.h"
#include "host/view/token.h"

namespace dtvr {

namespace {

constexpr int kDownloadJpegQuality = 92;

HttpResponse body_response(const HttpRequest& request, http::status status, const std::string& type,
                           std::string body) {
  HttpResponse response{status, request.version()};
  response.set(http::field::server, "dtvr view");
  response.set(http::field::content_type, type);
  // Every answer is the state of a live session: never cache it.
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = std::move(body);
  response.prepare_payload();
  return response;
}

HttpResponse page_response(const HttpRequest& request, const std::string& path) {
  // A target need not start with '/' ("?a", "*", ""): no page has such a name.
  if (path.empty() || path[0] != '/') return error_response(request, http::status::not_found, "no such page: " + path);
  const std::string name = path == "/" ? "index.html" : path.substr(1);
  const PageFile* file = find_page_file(name);
  if (!file) return error_response(request, http::status::not_found, "no such page: " + path);
  return body_response(request, http::status::ok, content_type(name), file->text);
}

HttpResponse post_scene(ServerContext& context, const HttpRequest& request) {
  try {
    const nlohmann::json patch = parse_network_json(request.body(), "scene patch");
    return json_response(request, http::status::ok, context.state.apply_patch(patch, false, std::nullopt));
  } catch (const Error& e) {
    return error_response(request, http::status::bad_request, e.what());
  }
}

HttpResponse histogram_response(ServerContext& context, const HttpRequest& request) {
  try {
    const nlohmann::json scene_file = context.state.scene();
    const VolumeDesc desc = parse_scene(scene_file, "/").volume;
    const std::string key = scene_file.at("volume").dump();
    const std::shared_ptr<const Volume> volume = context.volumes.get(key, desc);
    return json_response(request, http::status::ok,
                         {{"bins", context.volumes.histogram(key, desc)},
                          {"range", {volume->range_lo, volume->range_hi}}});
  } catch (const Error& e) {
    return error_response(request, http::status::internal_server_error, e.what());
  }
}

// The still frame in the asked format; the frame number says which one it is.
HttpResponse frame_response(const HttpRequest& request, const FramePtr& frame, const std::string& format) {
  if (!frame) return error_response(request, http::status::service_unavailable, "the view has ended");
  HttpResponse response =
      format == "exr"   ? body_response(request, http::status::ok, "image/x-exr", encode_exr(frame->image))
      : format == "jpg" ? body_response(request, http::status::ok, "image/jpeg",
                                        encode_jpeg(frame->image, frame->background, kDownloadJpegQuality))
                        : body_response(request, http::status::ok, "image/png",
                                        encode_png(frame->image, frame->background));
  response.set("X-Dtvr-Frame", std::to_string(frame->number));
  return response;
}

void wait_for_frame(ServerContext& context, const HttpRequest& request, const std::string& format,
                    std::function<void(HttpResponse)> respond) {
  boost::asio::io_context& io = context.io;
  // Called on the frame loop's thread: encode and answer on the server's.
  context.state.when_full_frame([&io, request, format, respond](const FramePtr& frame) {
    boost::asio::post(io, [request, format, respond, frame] { respond(frame_response(request, frame, format)); });
  });
}

// /api/info names the bricks and devices, which the frame loop knows once it has rendered
// a frame; the server answers before that (the page asks for it as it loads), so the
// first answer waits for that frame rather than being null.
void info_when_known(ServerContext& context, const HttpRequest& request, std::function<void(HttpResponse)> respond) {
  const nlohmann::json info = context.state.info();
  if (!info.is_null()) return respond(json_response(request, http::status::ok, info));
  context.state.when_full_frame([&context, request, respond](const FramePtr& frame) {
    boost::asio::post(context.io, [&context, request, respond, frame] {
      if (!frame) return respond(error_response(request, http::status::service_unavailable, "the view has ended"));
      respond(json_response(request, http::status::ok, context.state.info()));
    });
  });
}

void route_get(ServerContext& context, const HttpRequest& request, const std::string& path,
               std::function<void(HttpResponse)> respond) {
  if (path == "/api/scene") return respond(json_response(request, http::status::ok, context.state.scene()));
  if (path == "/api/info") return info_when_known(context, request, respond);
  if (path == "/api/histogram") return respond(histogram_response(context, request));
  for (const char* format : {"png", "jpg", "exr"})
    if (path == std::string("/api/frame.") + format) return wait_for_frame(context, request, format, respond);
  if (path.rfind("/api/", 0) == 0) return respond(error_response(request, http::status::not_found, "no such API: " + path));
  respond(page_response(request, path));
}

}  // namespace

std::string target_path(const std::string& target) { return target.substr(0, target.find('?')); }

std::string query_value(const std::string& target, const std::string& name) {
  const size_t q = target.find('?');
  if (q == std::string::npos) return "";
  const std::string query = target.substr(q + 1);
  size_t start = 0;
  while (start <= query.size()) {
    const size_t end = std::min(query.find('&', start), query.size());
    const std::string pair = query.substr(start, end - start);
    if (pair.rfind(name + "=", 0) == 0) return pair.substr(name.size() + 1);
    start = end + 1;
  }
  return "";
}

bool authorized(const HttpRequest& request, const std::string& token) {
  const auto header = request.find(http::field::authorization);
  if (header != request.end()) {
    const std::string value(header->value());
    if (value.rfind("Bearer ", 0) == 0 && same_token(value.substr(7), token)) return true;
  }
  return same_token(query_value(std::string(request.target()), "token"), token);
}

HttpResponse json_response(const HttpRequest& request, http::status status, const nlohmann::json& body) {
  // An error may quote the request's path, whose bytes need not be UTF-8: they become
  // U+FFFD instead of a type_error thrown out of the handler.
  return body_response(request, status, "application/json",
                       body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

HttpResponse error_response(const HttpRequest& request, http::status status, const std::string& message) {
  return json_response(request, status, {{"error", message}});
}

void route_request(ServerContext& context, const HttpRequest& request, std::function<void(HttpResponse)> respond) {
  const std::string path = target_path(std::string(request.target()));
  if (request.method() == http::verb::get) return route_get(context, request, path, respond);
  if (request.method() == http::verb::post && path == "/api/scene") return respond(post_scene(context, request));
  respond(error_response(request, http::status::method_not_allowed,
                         std::string(request.method_string()) + " " + path + ": not allowed"));
}

}  // namespace dtvr
