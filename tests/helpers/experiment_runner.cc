#include "tests/helpers/experiment_runner.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

#include "tests/helpers/test_paths.h"

namespace rl::testing {
namespace {

std::string ReadAll(const std::string& path, bool* found) {
  std::ifstream in(path);
  *found = in.good();
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

ExperimentRun RunExperiment(const std::string& script_and_args, const std::string& work) {
  ExperimentRun run;
  const std::string log_path = work + "/experiment.log";
  const std::string command = SourceDir() + "/deploy/experiments/" + script_and_args + " --work " + work + " > " +
                              log_path + " 2>&1";
  run.exit_status = std::system(command.c_str());
  bool found = false;
  run.log = ReadAll(log_path, &found);
  const std::string text = ReadAll(work + "/summary.json", &found);
  if (!found) {
    run.summary_error = work + "/summary.json was not written";
    return run;
  }
  auto summary = json::Parse(text);
  if (!summary.ok()) {
    run.summary_error = "summary.json: " + summary.status().message();
    return run;
  }
  run.summary = std::move(summary).value();
  run.has_summary = true;
  return run;
}

double SummaryNumber(const json::Value& summary, const char* key) {
  const json::Value* x = summary.Find(key);
  return x != nullptr && x->is_number() ? x->as_number() : NAN;
}

}  // namespace rl::testing
