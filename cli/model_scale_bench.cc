// s2g bench model-scale: `s2g model` on one scene scanned at 0.1, 1 and 10 million points (issue 10,
// "Memory and scale"). Each model runs in a fresh process, so its peak resident memory is its own
// (wait4's ru_maxrss); its stages' times (`--timings`) are compared with n log n between sizes.
// The children run with glibc's transparent huge pages (kHugePages) unless --no-huge-pages: on this
// virtual machine a page fault costs about 20 us, so that a stage touching a fresh 0.3 GB (the valid
// points at 10 million) is timed by its 4 KiB page faults, not its work.
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.h"
#include "s2g/core/io.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"

extern char** environ;

namespace s2g::cli {
namespace {
namespace fs = std::filesystem;

// The bound the issue sets on `s2g model` of 10 million points.
constexpr double kPeakRssLimitGiB = 4.0;
// A stage's growth between two sizes may exceed n log n's by this much before it is called worse:
// the spread of repeated timings of the same stage on this 2-core machine (measured up to 0.05).
constexpr double kGrowthSlack = 0.1;
// glibc's tunable for malloc to ask for transparent huge pages (madvise) on the memory it maps.
constexpr const char* kHugePages = "glibc.malloc.hugetlb=1";
// Stages shorter than this at the larger size are too short to time their growth.
constexpr double kMinTimedStageMs = 20.0;

// The Kinect preset's image scaled by `k` (focal lengths and principal point with it), so its rays
// sample the same view k^2 times as densely.
std::vector<scenes::SensorParam> ScaledImage(double k) {
  const double w = std::round(640 * k), h = std::round(480 * k);
  auto p = [](const char* key, double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return scenes::SensorParam{key, s.str(), "s2g bench model-scale"};
  };
  return {p("width", w), p("height", h), p("fx", 580 * w / 640), p("fy", 580 * h / 480), p("cx", (w - 1) / 2), p("cy", (h - 1) / 2)};
}

struct Child {
  int status = -1;
  std::string out;
  double peak_rss_gib = 0.0, seconds = 0.0;
  long page_faults = 0;  // minor: first touches of memory
};

// This process's environment, with `tunable` added to GLIBC_TUNABLES when not empty.
std::vector<std::string> Environment(const std::string& tunable) {
  std::vector<std::string> env;
  bool added = tunable.empty();
  for (char** e = environ; *e; ++e) {
    std::string v = *e;
    if (!added && v.rfind("GLIBC_TUNABLES=", 0) == 0) v += ":" + tunable, added = true;
    env.push_back(v);
  }
  if (!added) env.push_back("GLIBC_TUNABLES=" + tunable);
  return env;
}

// Runs this program with `args` in a fresh process with the environment `env`: its stdout, exit
// status, peak RSS, page faults and wall time.
Child RunSelf(const std::vector<std::string>& args, const std::vector<std::string>& env) {
  std::vector<char*> envp;
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::vector<char*> argv{const_cast<char*>(self.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int out[2];
  if (::pipe(out) != 0) throw Failure("s2g bench model-scale: pipe failed", 1);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  Child c;
  char buf[4096];
  for (ssize_t n; spawned == 0 && (n = ::read(out[0], buf, sizeof buf)) > 0;) c.out.append(buf, static_cast<std::size_t>(n));
  ::close(out[0]);
  if (spawned != 0) throw Failure("s2g bench model-scale: cannot start " + self, 1);
  int status = 0;
  struct rusage usage {};
  ::wait4(pid, &status, 0, &usage);
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.peak_rss_gib = static_cast<double>(usage.ru_maxrss) / (1024.0 * 1024.0);  // ru_maxrss is in KiB
  c.page_faults = usage.ru_minflt;
  return c;
}

// The "  time <stage>: <ms> ms" lines of `s2g model --timings`, in order.
std::vector<std::pair<std::string, double>> StageTimes(const std::string& out) {
  std::vector<std::pair<std::string, double>> stages;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find("  time "), colon = line.rfind(": ");
    if (at != 0 || colon == std::string::npos) continue;
    stages.emplace_back(line.substr(7, colon - 7), std::stod(line.substr(colon + 2)));
  }
  return stages;
}

struct Size {
  std::size_t points = 0;
  Child model;
  std::vector<std::pair<std::string, double>> stages;
};

// How a cost grows from n1 to n2 as an exponent of n: log(t2 / t1) / log(n2 / n1).
double Growth(double t1, double t2, double n1, double n2) { return std::log(t2 / t1) / std::log(n2 / n1); }

}  // namespace

void AddModelScaleBench(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "model-scale",
      "`s2g model` of one scene scanned by the Kinect preset with its image scaled to about 0.1, 1 and 10 million "
      "points, each in a fresh process: peak RSS (bound 4 GiB), wall time, page faults, and each stage's time and its "
      "growth against n log n");
  struct Args {
    std::string scene = "tabletop/box_can", dir;
    std::vector<double> millions{0.1, 1.0, 10.0};
    bool no_huge_pages = false;
  };
  static Args a;
  cmd->add_option("--scene", a.scene, "the scene (built-in name or file)")->default_val(a.scene);
  cmd->add_option("--millions", a.millions, "points of each scan, in millions (ascending)")->default_val(a.millions);
  cmd->add_flag("--no-huge-pages", a.no_huge_pages,
                std::string("run `s2g model` without ") + kHugePages + " (the default environment: each 4 KiB page of fresh memory faults)");
  cmd->add_option("-o,--output", a.dir, "folder for the scans and models (default: a fresh one under the temp folder, removed after)");
  cmd->callback([] {
    const scenes::Scene scene = Take(scenes::CompileScene(Take(scenes::LoadSceneSpec(a.scene))));
    const sim::SceneRaycaster raycaster(scene);
    const bool temporary = a.dir.empty();
    const fs::path dir = temporary ? fs::temp_directory_path() / ("s2g_bench_model_scale_" + std::to_string(::getpid())) : fs::path(a.dir);
    fs::create_directories(dir);
    auto valid = [](const core::PointCloud& c) {
      std::size_t n = 0;
      for (std::size_t i = 0; i < c.size(); ++i) n += c.valid(i);
      return n;
    };
    sim::ScanOptions so;
    so.seed = 1;
    const core::Pose X_WS = sim::SensorPose(scene.sensor);
    // Returns per pixel of the preset's own image, to choose each scale.
    const double per_pixel = static_cast<double>(valid(sim::ScanScene(scene, raycaster, *Take(sim::MakeSensor("kinect_v1")), X_WS, so).cloud)) / (640.0 * 480.0);
    std::vector<Size> sizes;
    for (double m : a.millions) {
      const double k = std::sqrt(m * 1e6 / (per_pixel * 640.0 * 480.0));
      const fs::path pcd = dir / ("scan_" + std::to_string(sizes.size()) + ".pcd");
      Size s;
      {
        const core::PointCloud cloud = sim::ScanScene(scene, raycaster, *Take(sim::MakeSensor("kinect_v1", ScaledImage(k))), X_WS, so).cloud;
        s.points = valid(cloud);
        Check(core::WritePcd(pcd, cloud));
      }
      s.model = RunSelf({"model", pcd.string(), "--up", "0", "0", "1", "--timings", "-o", (dir / ("model_" + std::to_string(sizes.size()))).string()},
                        Environment(a.no_huge_pages ? "" : kHugePages));
      if (s.model.status != 0) throw Failure("s2g bench model-scale: `s2g model` of " + pcd.string() + " failed:\n" + s.model.out, 1);
      s.stages = StageTimes(s.model.out);
      std::printf("model-scale %s: %9zu points  peak RSS %6.3f GiB%s  wall %7.2f s  page faults %ld%s\n", a.scene.c_str(), s.points,
                  s.model.peak_rss_gib, s.model.peak_rss_gib <= kPeakRssLimitGiB ? " (within 4 GiB)" : " (OVER 4 GiB)", s.model.seconds,
                  s.model.page_faults, a.no_huge_pages ? "" : " (huge pages)");
      std::fflush(stdout);
      sizes.push_back(std::move(s));
    }
    // Each stage's time at each size, and its growth exponent between consecutive sizes beside n log n's.
    std::printf("%-22s", "stage (ms)");
    for (const Size& s : sizes) std::printf(" %10.2fM", static_cast<double>(s.points) / 1e6);
    for (std::size_t i = 1; i < sizes.size(); ++i) std::printf("   growth %zu->%zu (n log n)", i - 1, i);
    std::printf("\n");
    int worse = 0;
    auto ms = [](const Size& s, const std::string& stage) {
      for (const auto& [name, t] : s.stages)
        if (name == stage) return t;
      return 0.0;  // a stage that did not run (a scan without objects, say)
    };
    for (const auto& [name, unused] : sizes.back().stages) {
      std::printf("%-22s", name.c_str());
      for (const Size& s : sizes) std::printf(" %11.1f", ms(s, name));
      for (std::size_t i = 1; i < sizes.size(); ++i) {
        const double n1 = static_cast<double>(sizes[i - 1].points), n2 = static_cast<double>(sizes[i].points);
        const double t1 = ms(sizes[i - 1], name), t2 = ms(sizes[i], name);
        const double nlogn = Growth(n1 * std::log(n1), n2 * std::log(n2), n1, n2);
        if (t2 < kMinTimedStageMs || t1 <= 0) {
          std::printf("   %8s (%4.2f)       ", "short", nlogn);
          continue;
        }
        const double g = Growth(t1, t2, n1, n2);
        const bool ok = g <= nlogn + kGrowthSlack;
        worse += !ok;
        std::printf("   %8.2f (%4.2f) %-6s", g, nlogn, ok ? "ok" : "WORSE");
      }
      std::printf("\n");
    }
    std::printf("model-scale: %d stage growth(s) worse than n log n (+%.1f)\n", worse, kGrowthSlack);
    if (temporary) fs::remove_all(dir);
  });
}

}  // namespace s2g::cli
