#include "tests/helpers/feature_scene.h"

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <sys/wait.h>

#include "tests/helpers/test_paths.h"

namespace rl::testing {

std::vector<Eigen::Vector2d> GaussianBlob(const Eigen::Vector2d& center, double sigma_m, int n,
                                          std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, sigma_m);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) out.emplace_back(center.x() + g(*rng), center.y() + g(*rng));
  return out;
}

std::vector<Eigen::Vector2d> NoisySegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                          double sigma_m, int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, sigma_m);
  const Eigen::Vector2d dir = (b - a).normalized();
  const Eigen::Vector2d normal(-dir.y(), dir.x());
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) out.push_back(a + u(*rng) * (b - a) + g(*rng) * normal);
  return out;
}

std::vector<Eigen::Vector2d> UniformClutter(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                            int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) out.emplace_back(ux(*rng), uy(*rng));
  return out;
}

void Append(const std::vector<Eigen::Vector2d>& more, std::vector<Eigen::Vector2d>* points) {
  points->insert(points->end(), more.begin(), more.end());
}

void WritePointsCsv(const std::string& path, const std::vector<Eigen::Vector2d>& points) {
  std::ofstream f(path);
  f << "x,y\n";
  char buf[96];
  for (const auto& p : points) {
    std::snprintf(buf, sizeof(buf), "%.17g,%.17g\n", p.x(), p.y());
    f << buf;
  }
}

int RunPythonReference(const std::string& script, const std::vector<std::string>& args,
                       std::string* output) {
  std::string cmd = "/usr/bin/python3 '" + SourceDir() + "/tests/localizer/radar/" + script + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " 2>&1";
  output->clear();
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buf;
  size_t got;
  while ((got = fread(buf.data(), 1, buf.size(), pipe)) > 0) output->append(buf.data(), got);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::vector<std::string>> ReadCsvRows(const std::string& path,
                                                  std::vector<std::string>* header) {
  std::ifstream f(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool first = true;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (first) {
      if (header != nullptr) *header = cells;
      first = false;
    } else {
      rows.push_back(cells);
    }
  }
  return rows;
}

}  // namespace rl::testing
