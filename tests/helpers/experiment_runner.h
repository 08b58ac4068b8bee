#pragma once

#include <string>

#include "common/json.h"

namespace rl::testing {

// One run of an experiment script (deploy/experiments/*.sh) that writes WORK/summary.json.
struct ExperimentRun {
  int exit_status = -1;  // std::system's result; 0 when the script ran through
  std::string log;       // the script's stdout and stderr (WORK/experiment.log)
  bool has_summary = false;
  std::string summary_error;  // why summary.json is absent or does not parse
  json::Value summary;
};

// Runs `SourceDir()/deploy/experiments/<script_and_args> --work WORK` with its output in
// WORK/experiment.log, and reads WORK/summary.json.
ExperimentRun RunExperiment(const std::string& script_and_args, const std::string& work);

// A number of the summary, NaN if the key is absent or not a number.
double SummaryNumber(const json::Value& summary, const char* key);

}  // namespace rl::testing
