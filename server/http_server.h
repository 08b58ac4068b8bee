#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "common/status.h"
#include "server/http_types.h"

namespace rl::server {

// Options of the HTTP transport. Defaults serve a fleet of a few dozen vehicles on one host.
struct HttpServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0 binds any free port (tests); Bind() returns the one chosen.
  // Worker threads. The transport is one thread per open connection: a keep-alive connection
  // holds its worker until it closes or idles out, and further connections wait in the queue.
  // More threads admit more concurrent clients at ~64 KiB of stack each.
  int num_threads = 16;
  // Largest request body accepted (413 beyond). Every endpoint is a GET, so this is small.
  int64_t max_body_bytes = 64 * 1024;
  // Requests served on one connection before it is closed (bounds a client's hold on a worker).
  int keep_alive_max_requests = 10000;
  // An idle keep-alive connection is closed after this; it is also the longest that shutdown
  // waits for idle connections.
  int keep_alive_timeout_s = 2;
  int read_timeout_s = 5;   // A client that stalls mid-request is dropped after this.
  int write_timeout_s = 5;

  Status Validate() const;
};

// Handles a routed request: the map service. Must not throw (a throw becomes a 500).
using RequestHandler = std::function<Response(Request&)>;
// Builds the answer to a request the transport itself rejected before routing (malformed
// request line 400, body too large 413, URI too long 414): `status` and the partial request.
using TransportErrorHandler = std::function<Response(const Request&, int status)>;

// The HTTP transport: the only part of the code base that sees the HTTP library
// (cpp-httplib). It turns wire requests into Request structs, hands them to the handler on its
// worker pool, and writes the Response back.
class HttpServer {
 public:
  HttpServer(HttpServerOptions options, RequestHandler handler, TransportErrorHandler on_error);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds the listening socket; returns the port. Fails with a message naming host and port.
  StatusOr<int> Bind();
  // Accepts and serves until Stop(); then stops accepting, lets the workers finish the requests
  // in flight, and returns. Call after Bind(), once.
  Status Serve();
  // Ends Serve() from any thread (not from a signal handler: see mapserver_main.cc). Safe to
  // call before Serve() starts, or more than once.
  void Stop();
  // True while Serve() is accepting.
  bool IsRunning() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rl::server
