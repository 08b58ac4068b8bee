// The HTTP adapter: the one file that includes <httplib.h>. Everything else in server/ works on
// plain Request/Response structs.
#include "server/http_server.h"

#include <httplib.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace rl::server {
namespace {

Request FromWire(const httplib::Request& wire) {
  Request request;
  request.method = wire.method;
  request.path = wire.path;
  request.query.reserve(wire.params.size());
  for (const auto& [key, value] : wire.params) request.query.emplace_back(key, value);
  request.headers.reserve(wire.headers.size());
  for (const auto& [key, value] : wire.headers) request.headers.emplace_back(key, value);
  request.body = wire.body;
  request.remote_addr = wire.remote_addr;
  return request;
}

void ToWire(Response response, httplib::Response* wire) {
  wire->status = response.status;
  for (auto& [key, value] : response.headers) wire->set_header(key, value);
  if (response.status == 304 || response.status == 204) {
    wire->body.clear();
  } else {
    wire->set_content(std::move(response.body), response.content_type.c_str());
  }
}

// True when the request announces a body, which httplib reads only for registered handlers
// (after the pre-routing hook), so such requests must take that path.
bool ExpectsBody(const httplib::Request& wire) {
  if (wire.has_header("Transfer-Encoding")) return true;
  const auto length = wire.get_header_value("Content-Length");
  return !length.empty() && length != "0";
}

}  // namespace

Status HttpServerOptions::Validate() const {
  if (host.empty()) return InvalidArgumentError("listen host is empty");
  if (port < 0 || port > 65535) {
    return InvalidArgumentError("listen port " + std::to_string(port) + " is outside 0..65535");
  }
  if (num_threads < 1 || num_threads > 1024) {
    return InvalidArgumentError("threads " + std::to_string(num_threads) +
                                " is outside 1..1024");
  }
  if (max_body_bytes < 0) return InvalidArgumentError("max_body_bytes is negative");
  if (keep_alive_max_requests < 1) return InvalidArgumentError("keep_alive_max_requests < 1");
  if (keep_alive_timeout_s < 1 || read_timeout_s < 1 || write_timeout_s < 1) {
    return InvalidArgumentError("timeouts must be at least 1 s");
  }
  return Status::Ok();
}

struct HttpServer::Impl {
  HttpServerOptions options;
  RequestHandler handler;
  TransportErrorHandler on_error;
  httplib::Server server;
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> serving{false};
  bool bound = false;

  void Dispatch(const httplib::Request& wire, httplib::Response& wire_response) {
    Request request = FromWire(wire);
    ToWire(handler(request), &wire_response);
  }
};

HttpServer::HttpServer(HttpServerOptions options, RequestHandler handler,
                       TransportErrorHandler on_error)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handler = std::move(handler);
  impl_->on_error = std::move(on_error);
  Impl* impl = impl_.get();
  httplib::Server& s = impl->server;
  const size_t threads = static_cast<size_t>(impl->options.num_threads);
  s.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  s.set_payload_max_length(static_cast<size_t>(impl->options.max_body_bytes));
  s.set_keep_alive_max_count(static_cast<size_t>(impl->options.keep_alive_max_requests));
  s.set_keep_alive_timeout(impl->options.keep_alive_timeout_s);
  s.set_read_timeout(impl->options.read_timeout_s);
  s.set_write_timeout(impl->options.write_timeout_s);
  s.set_tcp_nodelay(true);

  // Requests without a body go straight to our router: no regex matching per request.
  s.set_pre_routing_handler([impl](const httplib::Request& wire, httplib::Response& res) {
    if (ExpectsBody(wire)) return httplib::Server::HandlerResponse::Unhandled;
    impl->Dispatch(wire, res);
    return httplib::Server::HandlerResponse::Handled;
  });
  // Requests with a body: httplib reads it (up to max_body_bytes, else 413) and then routes
  // here; our router decides, so a POST to a GET route gets our 405.
  const auto with_body = [impl](const httplib::Request& wire, httplib::Response& res) {
    impl->Dispatch(wire, res);
  };
  s.Get(".*", with_body);
  s.Post(".*", with_body);
  s.Put(".*", with_body);
  s.Patch(".*", with_body);
  s.Delete(".*", with_body);
  s.Options(".*", with_body);
  // Called for every response with status >= 400. Ours carry a body already; an empty body
  // means httplib rejected the request itself (malformed, too large) before routing.
  s.set_error_handler(httplib::Server::HandlerWithResponse(
      [impl](const httplib::Request& wire, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        Request partial = FromWire(wire);
        ToWire(impl->on_error(partial, res.status), &res);
        return httplib::Server::HandlerResponse::Handled;
      }));
  s.set_exception_handler(
      [impl](const httplib::Request& wire, httplib::Response& res, std::exception_ptr) {
        Request partial = FromWire(wire);
        ToWire(impl->on_error(partial, 500), &res);
      });
}

HttpServer::~HttpServer() { Stop(); }

StatusOr<int> HttpServer::Bind() {
  RL_RETURN_IF_ERROR(impl_->options.Validate());
  const std::string& host = impl_->options.host;
  const int port = impl_->options.port;
  errno = 0;
  int bound_port = -1;
  if (port == 0) {
    bound_port = impl_->server.bind_to_any_port(host);
  } else if (impl_->server.bind_to_port(host, port)) {
    bound_port = port;
  }
  if (bound_port <= 0) {
    const std::string reason = errno != 0 ? std::strerror(errno) : "bind failed";
    return UnavailableError("cannot listen on " + host + ":" + std::to_string(port) + ": " +
                            reason);
  }
  impl_->bound = true;
  return bound_port;
}

Status HttpServer::Serve() {
  if (!impl_->bound) return FailedPreconditionError("Serve() before a successful Bind()");
  impl_->serving = true;
  // Stop() may have come before we were serving; it then waits for `serving` to drop.
  if (!impl_->stop_requested) impl_->server.listen_after_bind();
  impl_->serving = false;
  return Status::Ok();
}

void HttpServer::Stop() {
  impl_->stop_requested = true;
  // Between Serve() setting `serving` and httplib's accept loop starting, stop() would be lost;
  // wait for the loop to run (or for Serve() to return on its own).
  while (impl_->serving && !impl_->server.is_running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->server.stop();
}

bool HttpServer::IsRunning() const { return impl_->server.is_running(); }

}  // namespace rl::server
