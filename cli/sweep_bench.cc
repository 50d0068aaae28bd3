// s2g bench sweep: sweep throughput in trials per minute, and the time to report the run (issue 9,
// "Speed": a 100-trial report in at most 30 s); the process's resident memory every 100 trials, which
// must stay level however many trials run (issue 10, "a 1000-trial experiment runs in constant
// memory": `s2g bench sweep --trials 1000`), and beside it the heap memory in use, which tells the
// program's own growth from memory the allocator keeps.
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <utility>
#include <vector>

#include "commands.h"
#include "s2g/eval/experiment.h"
#include "s2g/reports/experiment_report.h"

namespace s2g::cli {
namespace {
// Trials between two readings of the resident memory.
constexpr std::size_t kMemoryEvery = 100;

// This process's resident set now, MiB (/proc/self/statm's second field, in pages).
double ResidentMiB() {
  std::ifstream statm("/proc/self/statm");
  double size = 0, resident = 0;
  statm >> size >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// The heap memory in use now, MiB (glibc's mallinfo2: allocated chunks, mapped ones included), as
// against the resident set: what the program holds, without what the allocator keeps free.
double HeapInUseMiB() {
  const struct mallinfo2 m = ::mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd) / (1024.0 * 1024.0);
}

struct Reading {
  std::size_t trials = 0;
  double resident_mib = 0, heap_mib = 0;
};
}  // namespace

void AddSweepBench(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "sweep", "Runs an experiment of N trials (one scene and sensor, seeds 1..N, the default settings) and prints trials per minute and the resident memory and heap in use every 100 trials, "
               "then times `s2g report` of it");
  struct Args {
    int trials = 100;
    std::string scene = "tabletop/box_can", sensor = "kinect_v1", out;
  };
  static Args a;
  cmd->add_option("--trials", a.trials, "trials (seeds 1..N)")->default_val(100)->check(CLI::PositiveNumber);
  cmd->add_option("--scene", a.scene, "the scene (built-in name or file)")->default_val("tabletop/box_can");
  cmd->add_option("--sensor", a.sensor, "the sensor (preset name or file)")->default_val("kinect_v1");
  cmd->add_option("-o,--output", a.out, "folder for the run (default: a fresh one under the system's temp folder, removed after)");
  OnRun(cmd, [] {
    namespace fs = std::filesystem;
    using Clock = std::chrono::steady_clock;
    eval::ExperimentSpec spec;
    spec.name = "sweep_bench";
    spec.scenes = {a.scene};
    spec.sensors = {a.sensor};
    spec.seeds.clear();
    for (int s = 1; s <= a.trials; ++s) spec.seeds.push_back(static_cast<std::uint64_t>(s));
    spec.sensor_page_scene = a.scene;
    Check(spec.Validate());
    const bool temporary = a.out.empty();
    const fs::path dir = temporary ? fs::temp_directory_path() / ("s2g_bench_sweep_" + std::to_string(::getpid())) : fs::path(a.out);
    if (fs::exists(dir / "results.sqlite")) throw Failure(dir.string() + ": holds a results database already; give a new folder");
    const auto t0 = Clock::now();
    std::vector<Reading> readings;
    const auto result = eval::RunExperiment(spec, dir, [&](std::size_t i, std::size_t n, const eval::TrialOutcome&) {
      if ((i + 1) % 10 == 0 || i + 1 == n) std::fprintf(stderr, "  %zu/%zu trials\n", i + 1, n);
      if ((i + 1) % kMemoryEvery == 0 || i + 1 == n) readings.push_back({i + 1, ResidentMiB(), HeapInUseMiB()});
    });
    Check(result.status, 1);
    const double run_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("memory (MiB) after trial: resident / heap in use");
    for (std::size_t k = 0; k < readings.size(); ++k)
      std::printf("%s %zu: %.1f / %.1f", k ? "," : "", readings[k].trials, readings[k].resident_mib, readings[k].heap_mib);
    if (readings.size() > 1)
      std::printf("; from trial %zu to %zu resident %+.1f MiB, heap in use %+.1f MiB", readings.front().trials, readings.back().trials,
                  readings.back().resident_mib - readings.front().resident_mib, readings.back().heap_mib - readings.front().heap_mib);
    std::printf("\n");
    const auto t1 = Clock::now();
    Check(reports::WriteRunReport(dir / "report", result.database, result.run_id), 1);
    const double report_s = std::chrono::duration<double>(Clock::now() - t1).count();
    reports::ExperimentReportOptions no_page;
    no_page.sensor_page = false;
    const auto t2 = Clock::now();
    Check(reports::WriteRunReport(dir / "report_tables", result.database, result.run_id, no_page), 1);
    const double report_nopage_s = std::chrono::duration<double>(Clock::now() - t2).count();
    std::printf("sweep: %d trials of %s by %s (default settings: %zu surface samples, %d grasps per object) in %.1f s: %.1f trials/min\n",
                a.trials, a.scene.c_str(), a.sensor.c_str(), spec.metric_samples, spec.grasps_per_object, run_s, 60.0 * a.trials / run_s);
    std::printf("report of the %d trials: %.1f s with the sensor page, %.1f s without it (goal: at most 30 s)\n", a.trials, report_s,
                report_nopage_s);
    if (temporary) fs::remove_all(dir);
  });
}

}  // namespace s2g::cli
