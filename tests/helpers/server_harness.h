#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/status.h"
#include "mapdb/map_store.h"
#include "server/http_server.h"
#include "server/log.h"
#include "server/map_service.h"

// After Eigen (via mapdb/): httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen headers
// included after it.
#include <httplib.h>

namespace rl::testing {

// The real map service and HTTP transport on a free loopback port, serving from a background
// thread until destroyed. Requests go through real sockets; drive it with NewClient().
class InProcessServer {
 public:
  static StatusOr<std::unique_ptr<InProcessServer>> Start(
      const mapdb::MapReader& store, server::MapServiceOptions options = {},
      server::HttpServerOptions http_options = {});
  ~InProcessServer();

  int port() const { return port_; }
  std::unique_ptr<httplib::Client> NewClient() const;
  const server::MapService& service() const { return *service_; }

 private:
  InProcessServer() = default;
  server::Logger logger_{server::LogLevel::kOff};
  std::unique_ptr<server::MapService> service_;
  std::unique_ptr<server::HttpServer> http_;
  std::thread thread_;
  int port_ = 0;
};

// The `mapserver` binary of this build, run as a child process with `--listen 127.0.0.1:0`; the
// port is read from its "listening on" log line. stderr goes to a file (log()).
class MapserverProcess {
 public:
  // `args` come after the program name, e.g. {"--db", path}. Waits up to 10 s for the port.
  static StatusOr<std::unique_ptr<MapserverProcess>> Start(const std::vector<std::string>& args);
  ~MapserverProcess();  // SIGKILLs a process that is still running.

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  void Signal(int signal_number) const;
  // Exit code (>= 0), or -signal when killed by a signal; DeadlineExceeded-like Unavailable
  // error when it has not exited within timeout_s.
  StatusOr<int> WaitExit(double timeout_s);
  // Everything the process wrote to stderr so far.
  std::string log() const;

 private:
  MapserverProcess() = default;
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_path_;
  bool exited_ = false;
};

// Runs the mapserver binary to completion with `args` and returns (exit code, stdout+stderr).
StatusOr<std::pair<int, std::string>> RunMapserver(const std::vector<std::string>& args);

}  // namespace rl::testing
