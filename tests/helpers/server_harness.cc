#include "tests/helpers/server_harness.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "tests/helpers/test_paths.h"

namespace rl::testing {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string MapserverBinary() { return BinaryDir() + "/bin/mapserver"; }

// fork + exec with stdout and stderr redirected to `log_path`.
StatusOr<pid_t> Spawn(const std::vector<std::string>& args, const std::string& log_path) {
  std::vector<std::string> argv_storage = {MapserverBinary()};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return InternalError("fork failed");
  if (pid == 0) {
    FILE* log = std::fopen(log_path.c_str(), "w");
    if (log == nullptr) _exit(126);
    dup2(fileno(log), 1);
    dup2(fileno(log), 2);
    // The test runner may block signals; the child starts with a clean mask.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

StatusOr<std::unique_ptr<InProcessServer>> InProcessServer::Start(
    const mapdb::MapReader& store, server::MapServiceOptions options,
    server::HttpServerOptions http_options) {
  std::unique_ptr<InProcessServer> s(new InProcessServer());
  s->service_ = std::make_unique<server::MapService>(store, options, &s->logger_);
  http_options.host = "127.0.0.1";
  http_options.port = 0;
  server::MapService* service = s->service_.get();
  s->http_ = std::make_unique<server::HttpServer>(
      http_options, [service](server::Request& r) { return service->Handle(r); },
      [service](const server::Request& r, int status) {
        return service->HandleTransportError(r, status);
      });
  RL_ASSIGN_OR_RETURN(s->port_, s->http_->Bind());
  server::HttpServer* http = s->http_.get();
  s->thread_ = std::thread([http] { (void)http->Serve(); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!http->IsRunning()) {
    if (std::chrono::steady_clock::now() > deadline) return UnavailableError("server not up");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return s;
}

InProcessServer::~InProcessServer() {
  if (http_) http_->Stop();
  if (thread_.joinable()) thread_.join();
}

std::unique_ptr<httplib::Client> InProcessServer::NewClient() const {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port_);
  client->set_connection_timeout(5);
  client->set_read_timeout(10);
  return client;
}

StatusOr<std::unique_ptr<MapserverProcess>> MapserverProcess::Start(
    const std::vector<std::string>& args) {
  std::unique_ptr<MapserverProcess> p(new MapserverProcess());
  p->log_path_ = MakeTempDir("rl_mapserver_log") + "/stderr.log";
  std::vector<std::string> full = args;
  full.push_back("--listen");
  full.push_back("127.0.0.1:0");
  RL_ASSIGN_OR_RETURN(p->pid_, Spawn(full, p->log_path_));
  const std::string marker = "listening on 127.0.0.1:";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string log = ReadFile(p->log_path_);
    const size_t at = log.find(marker);
    if (at != std::string::npos) {
      p->port_ = std::atoi(log.c_str() + at + marker.size());
      if (p->port_ > 0) return p;
    }
    int status = 0;
    if (waitpid(p->pid_, &status, WNOHANG) == p->pid_) {
      p->exited_ = true;
      return UnavailableError("mapserver exited before listening: " + log);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return UnavailableError("mapserver did not log its port within 10 s: " + p->log());
}

MapserverProcess::~MapserverProcess() {
  if (pid_ > 0 && !exited_) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

void MapserverProcess::Signal(int signal_number) const { kill(pid_, signal_number); }

StatusOr<int> MapserverProcess::WaitExit(double timeout_s) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (WIFSIGNALED(status)) return -WTERMSIG(status);
      return InternalError("unexpected wait status");
    }
    if (std::chrono::steady_clock::now() > deadline) {
      return UnavailableError("mapserver still running after " + std::to_string(timeout_s) +
                              " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::string MapserverProcess::log() const { return ReadFile(log_path_); }

StatusOr<std::pair<int, std::string>> RunMapserver(const std::vector<std::string>& args) {
  const std::string log_path = MakeTempDir("rl_mapserver_run") + "/out.log";
  RL_ASSIGN_OR_RETURN(const pid_t pid, Spawn(args, log_path));
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return UnavailableError("mapserver did not exit within 20 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  return std::make_pair(code, ReadFile(log_path));
}

}  // namespace rl::testing
