#pragma once
#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>

#include "s2g/core/status.h"

namespace s2g::cli {

constexpr int kExitBadInput = 2;

/// Thrown by a subcommand to stop with a message and an exit status (2: bad input).
struct Failure : std::runtime_error {
  Failure(const std::string& message, int code = kExitBadInput) : std::runtime_error(message), exit_code(code) {}
  int exit_code;
};

/// Throws Failure(status.message()) when the status is not ok.
inline void Check(const core::Status& status, int code = kExitBadInput) {
  if (!status.ok()) throw Failure(status.message(), code);
}
template <class T>
T Take(core::Result<T>&& r, int code = kExitBadInput) {
  Check(r.status(), code);
  return std::move(r).value();
}

/// Sets what a subcommand does. main() runs it after parsing, in one TBB arena of the thread count
/// that `s2g --threads N` gives (every command's parallel work runs there).
void OnRun(CLI::App* cmd, std::function<void()> action);
/// The thread count of `s2g --threads N` (0: all cores), for the benchmarks that print it.
int Threads();

void AddScenesCommand(CLI::App& app);
void AddScanCommand(CLI::App& app);
void AddModelCommand(CLI::App& app);
void AddGraspCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddRunCommand(CLI::App& app);
void AddResultsCommands(CLI::App& app);  // report, merge, results query
void AddSuperviseCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddSweepBench(CLI::App& bench);  // s2g bench sweep (sweep_bench.cc)
void AddModelScaleBench(CLI::App& bench);  // s2g bench model-scale (model_scale_bench.cc)

}  // namespace s2g::cli
