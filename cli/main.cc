// The s2g program: one subcommand per stage (scenes, scan, model, grasp, eval) and `run`, which
// runs a whole experiment. Bad input exits with status 2 and one message naming the file and problem.
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <iostream>

#include "commands.h"
#include "s2g/core/memory.h"

namespace s2g::cli {
namespace {
std::function<void()> action;  // the parsed subcommand's (OnRun)
int threads = 0;               // s2g --threads
}  // namespace

void OnRun(CLI::App* cmd, std::function<void()> run) {
  cmd->callback([run = std::move(run)] { action = run; });
}
int Threads() { return threads; }
}  // namespace s2g::cli

int main(int argc, char** argv) {
  CLI::App app{
      "scan2grasp: a ground-truth testbed for single-view 3D modeling and grasping.\n"
      "Stages: scenes -> scan -> model -> grasp -> eval; `s2g run` runs them all into a report.",
      "s2g"};
  s2g::core::KeepFreedBuffers();
  app.require_subcommand(1);
  app.set_version_flag("--version", "s2g 0.1.0");
  // Inherited by the subcommands: `s2g scan ... --threads 2` sets the global option too.
  app.fallthrough();
  app.add_option("--threads", s2g::cli::threads,
                 "threads of any command's parallel work, before or after the subcommand (0 = all cores; more "
                 "than the cores runs that many); the results do not depend on it")
      ->default_val(0)
      ->check(CLI::NonNegativeNumber);
  s2g::cli::AddScenesCommand(app);
  s2g::cli::AddScanCommand(app);
  s2g::cli::AddModelCommand(app);
  s2g::cli::AddSuperviseCommand(app);
  s2g::cli::AddGraspCommand(app);
  s2g::cli::AddEvalCommand(app);
  s2g::cli::AddRunCommand(app);
  s2g::cli::AddResultsCommands(app);
  s2g::cli::AddBenchCommand(app);
  try {
    app.parse(argc, argv);
    // Both: the implicit arena never runs more threads than the machine has cores, and an arena
    // gets no more workers than the global limit (the cores) without a global_control.
    const int n = s2g::cli::threads > 0 ? s2g::cli::threads : tbb::this_task_arena::max_concurrency();
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n));
    tbb::task_arena arena(n);
    if (s2g::cli::action) arena.execute([] { s2g::cli::action(); });
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return s2g::cli::kExitBadInput;
  } catch (const s2g::cli::Failure& e) {
    std::cerr << "s2g: " << e.what() << "\n";
    return e.exit_code;
  } catch (const std::exception& e) {
    std::cerr << "s2g: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
