// End-to-end tests of the s2g program: bad input, determinism, the file contracts, a whole run.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <set>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "temp_dir.h"
#include "test_paths.h"

namespace {
namespace fs = std::filesystem;
using s2g::testing::Slurp;

struct Ran {
  int status = -1;
  std::string out, err;
};

// Runs the command through the shell, capturing stdout and stderr separately.
Ran RunShell(const std::string& args, const fs::path& cwd) {
  const fs::path err_file = cwd / ".stderr";
  const std::string cmd = "cd '" + cwd.string() + "' && " + args + " 2> '" + err_file.string() + "'";
  Ran r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  fs::remove(err_file);
  return r;
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

class cli_EndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("s2g_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Ran S2g(const std::string& args) { return RunShell(std::string("'") + S2G_BINARY + "' " + args, dir_); }
  // `s2g run` of a one-trial experiment (box_can, seed 4, one grasp per object) into out/, with `extra`
  // keys added.
  Ran RunTinyExperiment(const std::string& name, const std::string& extra) {
    Write("exp.yaml", "name: " + name + "\nscenes: [tabletop/box_can]\nseeds: [4]\ngrasps_per_object: 1\nmetric_samples: 5000\n"
                      "sensor_page_scene: tabletop/box_can\n" + extra);
    return S2g("run exp.yaml -o out");
  }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  // The one integer an SQL query of the database gives (by Python's sqlite3, not our reader), or -1.
  int SqlInt(const fs::path& database, const std::string& sql) {
    const std::string out = SqlRows(database, sql);
    return out.empty() ? -1 : std::stoi(out);
  }
  // Every row of an SQL query, one per line, values joined by '|' (by Python's sqlite3); "" on error.
  std::string SqlRows(const fs::path& database, std::string sql) {
    for (std::size_t at = sql.find('\''); at != std::string::npos; at = sql.find('\'', at + 5)) sql.replace(at, 1, "'\"'\"'");
    const Ran r = RunShell("python3 -c 'import sqlite3, sys; [print(\"|\".join(map(str, row))) for row in "
                           "sqlite3.connect(sys.argv[1]).execute(sys.argv[2])]' '" + database.string() + "' '" + sql + "'",
                           dir_);
    return r.status == 0 ? r.out : "";
  }
  // The folder holds nothing but the inputs the test wrote.
  void ExpectOnly(const std::set<std::string>& names) {
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_TRUE(names.count(e.path().filename().string())) << "left behind: " << e.path();
  }
  fs::path dir_;
};

constexpr const char* kGoodScene =
    "name: t\n"
    "support: {size: [1.0, 0.7, 0.04], height: 0.74}\n"
    "objects:\n"
    "  - {name: can, shape: cylinder, radius: 0.035, height: 0.11, position: [0.0, 0.0]}\n"
    "sensor: {model: kinect_v1, position: [0.0, -0.85, 1.3], look_at: [0.0, 0.0, 0.78]}\n";

// Replaces the can line of the good scene.
std::string SceneWith(const std::string& can_line) {
  std::string s = kGoodScene;
  const std::string old = "  - {name: can, shape: cylinder, radius: 0.035, height: 0.11, position: [0.0, 0.0]}";
  s.replace(s.find(old), old.size(), can_line);
  return s;
}

TEST_F(cli_EndToEnd, MissingSceneFileNamesItAndExits2) {
  const Ran r = S2g("scan nosuch.yaml -o scan.pcd");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nosuch.yaml"), std::string::npos) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  ExpectOnly({});
}

TEST_F(cli_EndToEnd, MissingScanFileNamesItAndExits2) {
  const Ran r = S2g("model missing.pcd -o model");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.pcd"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  ExpectOnly({});
}

TEST_F(cli_EndToEnd, MalformedScenesGiveOneMessageWithFileLineAndKey) {
  struct Case {
    std::string line, expect;
  };
  const Case cases[] = {
      {"  - {name: can, shape: cylinder, radiuss: 0.035, height: 0.11, position: [0.0, 0.0]}", "unknown key 'radiuss'"},
      {"  - {name: can, shape: cylinder, radius: abc, height: 0.11, position: [0.0, 0.0]}", "radius: expected a number"},
      {"  - {name: can, shape: box, size: [0.1, -0.2, 0.1], position: [0.0, 0.0]}", "size: sizes must be positive"},
      {"  - {name: can, shape: cylinder, radius: 0.035, height: -0.11, position: [0.0, 0.0]}", "height: must be positive"},
      {"  - {name: can, shape: cylinder, radius: 0.035, height: 0.11, position: [0.0, 0.0]", "YAML syntax error"},
      {"  - {name: can, shape: box, size: [1e300, 0.1, 0.1], position: [0.0, 0.0]}", "size: sizes must be at most 100 m"},
      {"  - {name: can, shape: cylinder, radius: 0.035, height: 0.11, position: [0.0, 0.0]}\n"
       "  - {name: box, shape: box, size: [0.1, 0.1, 0.1], position: [0.06, 0.0]}",
       "objects 'can' and 'box' interpenetrate by 25.0 mm"},
      {"  - {name: can, shape: mesh, file: open.obj, position: [0.0, 0.0]}", "open.obj' is open: 3 edges border one face only"},
      {"  - {name: can, shape: mesh, file: empty.obj, position: [0.0, 0.0]}", "empty.obj: empty file (0 bytes)"},
  };
  Write("open.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n");
  Write("empty.obj", "");
  for (const auto& c : cases) {
    Write("bad.yaml", SceneWith(c.line));
    const Ran r = S2g("scan bad.yaml -o scan.pcd");
    EXPECT_EQ(r.status, 2) << c.line;
    EXPECT_NE(r.err.find("bad.yaml:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    ExpectOnly({"bad.yaml", "open.obj", "empty.obj"});
  }
  // The line number is that of the offending object (line 4 of the file).
  Write("bad.yaml", SceneWith(cases[0].line));
  EXPECT_NE(S2g("scan bad.yaml -o scan.pcd").err.find("bad.yaml:4:"), std::string::npos);
}

// An unknown sensor or sensor parameter, from the command line or the scene file, is named in one
// line that lists the valid ones (and suggests the nearest parameter); exit 2, nothing written.
TEST_F(cli_EndToEnd, UnknownSensorOrParameterIsNamedWithTheValidOnes) {
  struct Case {
    std::string args, scene, expect;
  };
  std::string in_scene = kGoodScene;
  in_scene.replace(in_scene.find("look_at: [0.0, 0.0, 0.78]}"), 26, "look_at: [0.0, 0.0, 0.78], baseline: 0.08}");
  const Case cases[] = {
      {"--sensor kinect_v2", kGoodScene, "unknown sensor 'kinect_v2' (valid: "},
      {"--set baseline=0.08", kGoodScene, "unknown sensor parameter 'baseline' (did you mean 'baseline_m'? valid: "},
      {"--set baseline_m=far", kGoodScene, "sensor parameter 'baseline_m': expected a finite number, got 'far'"},
      {"--set baseline_m=-1", kGoodScene, "baseline_m must lie in (0, 10) m"},
      {"--set nokey", kGoodScene, "expected KEY=VALUE"},
      {"", in_scene, "scene.yaml:5: unknown sensor parameter 'baseline' (did you mean 'baseline_m'?"},
  };
  for (const auto& c : cases) {
    Write("scene.yaml", c.scene);
    const Ran r = S2g("scan scene.yaml " + c.args + " -o scan.pcd");
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    ExpectOnly({"scene.yaml"});
  }
  // The valid sensors are listed by name.
  const Ran r = S2g("scan scene.yaml --sensor nosuch -o scan.pcd");
  for (const char* name : {"kinect_v1", "sandia_sl"}) EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
  // --list-sensors prints one line per preset.
  const Ran list = S2g("scan --list-sensors");
  EXPECT_EQ(list.status, 0);
  EXPECT_NE(list.out.find("kinect_v1  kind=structured_light"), std::string::npos) << list.out;
}

TEST_F(cli_EndToEnd, TruncatedPcdIsRejectedWithoutPartialOutput) {
  Write("scene.yaml", kGoodScene);
  ASSERT_EQ(S2g("scan scene.yaml --seed 3 -o scan.pcd").status, 0);
  const std::string full = Slurp(dir_ / "scan.pcd");
  std::ofstream(dir_ / "cut.pcd", std::ios::binary) << full.substr(0, full.size() * 2 / 3);
  const Ran r = S2g("model cut.pcd -o model");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cut.pcd"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  ExpectOnly({"scene.yaml", "scan.pcd", "scan.json", "cut.pcd"});
}

TEST_F(cli_EndToEnd, SameSeedGivesByteIdenticalScans) {
  ASSERT_EQ(S2g("scan tabletop/box_can --seed 5 -o a.pcd").status, 0);
  ASSERT_EQ(S2g("scan tabletop/box_can --seed 5 -o b.pcd").status, 0);
  ASSERT_EQ(S2g("scan tabletop/box_can --seed 6 -o c.pcd").status, 0);
  const std::string a = Slurp(dir_ / "a.pcd"), b = Slurp(dir_ / "b.pcd"), c = Slurp(dir_ / "c.pcd");
  EXPECT_GT(a.size(), 100000u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// Every file below `dir` by its path relative to it, with its bytes.
std::map<std::string, std::string> FilesBelow(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).generic_string()] = Slurp(e.path());
  return files;
}

// The files that hold timings, kept apart from the results: `<stem>.timings.<ext>` beside a results
// file, the report's timings page and its plot.
bool IsTimings(const std::string& path) {
  return path.find(".timings.") != std::string::npos || path == "out/report/timings.html" ||
         path == "out/report/img/plot_time_per_stage.svg";
}

// Issue 10, item 4: scan (PCD and sidecar), model, grasp, eval and a small experiment (database,
// artifacts, report) of the one-can scene give the same bytes with 1, 2 and 4 threads and in two
// runs of each, every command a fresh process in a folder of its own (so an absolute path would
// show too); only the timings files differ, and they are there.
TEST_F(cli_EndToEnd, EveryCommandGivesTheSameBytesWithOneTwoAndFourThreads) {
  const std::string commands[] = {
      "scan scene.yaml --seed 3 -o scan.pcd",
      "model scan.pcd -o model",
      "grasp model/world.json --scene scene.yaml --trials 1 --seed 3 -o grasps.json",
      "eval --scene scene.yaml --model model --scan scan.pcd --samples 2000 -o metrics.json",
      "run exp.yaml -o out"};
  std::map<std::string, std::string> first;
  for (int threads : {1, 2, 4})
    for (int run = 1; run <= 2; ++run) {
      const fs::path dir = dir_ / ("threads" + std::to_string(threads) + "_run" + std::to_string(run));
      fs::create_directories(dir);
      std::ofstream(dir / "scene.yaml") << kGoodScene;
      std::ofstream(dir / "exp.yaml") << "name: det\nscenes: [scene.yaml]\nseeds: [4]\ngrasps_per_object: 1\n"
                                         "metric_samples: 2000\nsensor_page_scene: scene.yaml\n";
      for (const std::string& c : commands) {
        const Ran r = RunShell("'" + std::string(S2G_BINARY) + "' --threads " + std::to_string(threads) + " " + c, dir);
        ASSERT_EQ(r.status, 0) << c << "\n" << r.err;
      }
      std::map<std::string, std::string> files = FilesBelow(dir);
      for (const std::string timings : {"metrics.timings.json", "out/results.timings.sqlite", "out/report/timings.html",
                                        "out/trials/scene_yaml/kinect_v1_seed4/metrics.timings.json"})
        EXPECT_EQ(files.erase(timings), 1u) << timings;
      for (auto it = files.begin(); it != files.end();) it = IsTimings(it->first) ? files.erase(it) : std::next(it);
      if (first.empty()) {
        first = std::move(files);
        for (const std::string f : {"scan.pcd", "scan.json", "model/world.json", "model/model.ply", "model/segments.pcd",
                                    "model/world.urdf", "grasps.json", "metrics.json", "out/results.sqlite", "out/report/index.html",
                                    "out/report/summary.md", "out/report/sensors.html", "out/report/trial_0.html",
                                    "out/trials/scene_yaml/kinect_v1_seed4/scan.pcd",
                                    "out/trials/scene_yaml/kinect_v1_seed4/metrics.json"})
          EXPECT_TRUE(first.count(f)) << f;
        continue;
      }
      std::string names_first, names;
      for (const auto& [name, bytes] : first) names_first += name + "\n";
      for (const auto& [name, bytes] : files) names += name + "\n";
      ASSERT_EQ(names, names_first) << threads << " threads, run " << run;
      for (const auto& [name, bytes] : first)
        EXPECT_TRUE(files[name] == bytes) << name << " differs with " << threads << " threads, run " << run;
    }
  EXPECT_GT(first.size(), 30u);
}

// The PCD header's value for `key` ("FIELDS", "HEIGHT", ...): the rest of its line.
std::string PcdHeader(const std::string& pcd, const std::string& key) {
  const auto at = pcd.find("\n" + key + " ");
  if (at == std::string::npos) return "";
  const auto begin = at + key.size() + 2;
  return pcd.substr(begin, pcd.find('\n', begin) - begin);
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

// A settled tabletop (issue 9) by name: the same YAML from two processes, scanned end to end, and its
// YAML file scanned to the same points; a bad name is one message and no file.
TEST_F(cli_EndToEnd, SettledTabletopWritesOutAndScans) {
  const Ran a = S2g("scenes show generated/settled-3 --yaml"), b = S2g("scenes show generated/settled-3 --yaml");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(Count(a.out, "pose: {position: ["), 5) << a.out;
  Write("settled.yaml", a.out);
  const Ran by_name = S2g("scan generated/settled-3 --seed 2 -o named.pcd");
  ASSERT_EQ(by_name.status, 0) << by_name.err;
  const Ran by_file = S2g("scan settled.yaml --seed 2 -o file.pcd");
  ASSERT_EQ(by_file.status, 0) << by_file.err;
  const std::string pcd = Slurp(dir_ / "named.pcd"), side = Slurp(dir_ / "named.json");
  EXPECT_EQ(PcdHeader(pcd, "WIDTH"), "640");
  EXPECT_GT(pcd.size(), 100000u);
  EXPECT_NE(side.find("generated/settled-3"), std::string::npos);
  for (std::size_t at = a.out.find("name: \"", a.out.find("objects:")); at != std::string::npos;
       at = a.out.find("name: \"", at + 1)) {
    const std::string object = a.out.substr(at + 7, a.out.find('"', at + 7) - at - 7);
    EXPECT_NE(side.find("\"" + object + "\""), std::string::npos) << object << " in the label map";
  }
  EXPECT_EQ(Slurp(dir_ / "file.pcd"), pcd) << "the scene file gives the scan of the name";
  const Ran bad = S2g("scan generated/settled-3-n0 -o bad.pcd");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("generated/settled-3-n0: the object count 'n0' is not n1..n20"), std::string::npos) << bad.err;
  EXPECT_EQ(Lines(bad.err), 1) << bad.err;
  ExpectOnly({"settled.yaml", "named.pcd", "named.json", "file.pcd", "file.json"});
}

TEST_F(cli_EndToEnd, MultiViewScansAreUnorganizedWithAViewField) {
  const Ran r = S2g("scan tabletop/box_can --views 3 --seed 1 -o mv.pcd");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("3 views around look_at over 90 deg"), std::string::npos) << r.out;
  const std::string pcd = Slurp(dir_ / "mv.pcd"), side = Slurp(dir_ / "mv.json");
  EXPECT_EQ(PcdHeader(pcd, "HEIGHT"), "1");
  EXPECT_EQ(PcdHeader(pcd, "WIDTH"), PcdHeader(pcd, "POINTS"));
  EXPECT_GT(std::stol(PcdHeader(pcd, "POINTS")), 300000L);  // three views of ~150k returns each
  EXPECT_NE((" " + PcdHeader(pcd, "FIELDS") + " ").find(" view "), std::string::npos)
      << PcdHeader(pcd, "FIELDS");
  EXPECT_EQ(Count(side, "\"X_WS_registered\""), 3) << side;
  EXPECT_EQ(Count(side, "\"registration_error\""), 3) << side;
  EXPECT_NE(side.find("\"organized\": false"), std::string::npos);
  EXPECT_NE(side.find("\"returns\": " + PcdHeader(pcd, "POINTS")), std::string::npos);

  // A scene that lists its views is scanned from them, without --views.
  Write("views.yaml", [&] {
    std::string s = kGoodScene;
    const std::string old =
        "sensor: {model: kinect_v1, position: [0.0, -0.85, 1.3], look_at: [0.0, 0.0, 0.78]}\n";
    s.replace(s.find(old), old.size(),
              "sensor:\n  model: kinect_v1\n  views:\n"
              "    - {position: [0.0, -0.85, 1.3], look_at: [0.0, 0.0, 0.78]}\n"
              "    - {position: [0.85, 0.0, 1.3], look_at: [0.0, 0.0, 0.78]}\n");
    return s;
  }());
  const Ran v = S2g("scan views.yaml -o v.pcd");
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_NE(v.out.find("2 views from the scene file"), std::string::npos) << v.out;
  EXPECT_EQ(Count(Slurp(dir_ / "v.json"), "\"X_WS_registered\""), 2);
  EXPECT_EQ(PcdHeader(Slurp(dir_ / "v.pcd"), "HEIGHT"), "1");
}

TEST_F(cli_EndToEnd, BadMultiViewOptionsNameTheOptionAndExit2) {
  const std::pair<std::string, std::string> cases[] = {
      {"--views 1", "--views"},
      {"--views 0", "--views"},
      {"--views 3 --registration-sigma-mm -1", "--registration-sigma-mm"},
      {"--views 3 --registration-sigma-deg -0.5", "--registration-sigma-deg"},
      {"--views 3 --view-arc-deg 400", "--view-arc-deg"},
      // A single-view scan has no registration to be off.
      {"--registration-sigma-mm 2", "--registration-sigma-mm"},
  };
  for (const auto& [args, option] : cases) {
    const Ran r = S2g("scan tabletop/box_can " + args + " -o x.pcd");
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find(option), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    ExpectOnly({});
  }
}

// A gripper file with an unknown key or a negative width: one message naming the file, the line and
// the key, exit 2, nothing written; the same from an experiment file's `gripper:`.
TEST_F(cli_EndToEnd, BadGripperFilesNameFileLineAndKeyAndExit2) {
  const std::string good =
      "name: mine\nmax_opening_m: 0.08\nmax_grip_force_n: 70\npalm_size_m: [0.2, 0.06, 0.06]\n"
      "finger: {thickness_m: 0.012, width_m: 0.02, length_m: 0.055, pad_length_m: 0.02, mass_kg: 0.05}\n";
  Write("unknown.yaml", good + "colour: red\n");
  std::string negative = good;
  negative.replace(negative.find("width_m: 0.02"), 13, "width_m: -0.02");
  Write("negative.yaml", negative);
  for (const auto& [file, expected] : {std::pair{"unknown.yaml", "unknown.yaml:6: gripper: unknown key 'colour'"},
                                       {"negative.yaml", "negative.yaml:5: finger.width_m: must be positive, got -0.02"}}) {
    const Ran r = S2g(std::string("grasp world.json --scene tabletop/box_can --gripper ") + file + " -o grasps.json");
    EXPECT_EQ(r.status, 2) << file;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
  }
  const Ran e = RunTinyExperiment("bad_gripper", "gripper: negative.yaml\n");
  EXPECT_EQ(e.status, 2);
  EXPECT_NE(e.err.find("exp.yaml:7: gripper: "), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("finger.width_m: must be positive"), std::string::npos) << e.err;
  ExpectOnly({"unknown.yaml", "negative.yaml", "exp.yaml"});
}

TEST_F(cli_EndToEnd, ModelGraspEvalChain) {
  ASSERT_EQ(S2g("scan tabletop/box_can --seed 2 -o scan.pcd").status, 0);
  const Ran mr = S2g("model scan.pcd -o model --timings");
  ASSERT_EQ(mr.status, 0) << mr.err;
  for (const char* f : {"world.json", "model.ply", "segments.pcd", "objects/2.ply", "objects/3.ply"})
    EXPECT_TRUE(fs::exists(dir_ / "model" / f)) << f;
  for (const char* stage : {"valid points", "up", "support", "structure", "normals and clusters", "rsd", "fits", "join", "split", "choose"})
    EXPECT_NE(mr.out.find(std::string("  time ") + stage + ": "), std::string::npos) << stage << " in\n" << mr.out;
  EXPECT_NE(Slurp(dir_ / "model" / "world.json").find("\"up_source\": \"detected\""), std::string::npos);
  const Ran g = S2g("grasp model/world.json --scene tabletop/box_can --trials 2 -o grasps.json");
  ASSERT_EQ(g.status, 0) << g.err;
  EXPECT_NE(Slurp(dir_ / "grasps.json").find("\"success\": true"), std::string::npos);
  // The same seed gives the same grasps and outcomes in a fresh process, with 1 and with 2 threads;
  // another seed other grasps.
  ASSERT_EQ(S2g("grasp model/world.json --scene tabletop/box_can --trials 2 --threads 1 -o one.json").status, 0);
  ASSERT_EQ(S2g("grasp model/world.json --scene tabletop/box_can --trials 2 --threads 2 -o two.json").status, 0);
  ASSERT_EQ(S2g("grasp model/world.json --scene tabletop/box_can --trials 2 --seed 1 -o other.json").status, 0);
  EXPECT_EQ(Slurp(dir_ / "one.json"), Slurp(dir_ / "grasps.json"));
  EXPECT_EQ(Slurp(dir_ / "two.json"), Slurp(dir_ / "grasps.json"));
  EXPECT_NE(Slurp(dir_ / "other.json"), Slurp(dir_ / "grasps.json"));
  const Ran e = S2g("eval --scene tabletop/box_can --model model --scan scan.pcd -o metrics.json");
  ASSERT_EQ(e.status, 0) << e.err;
  const std::string m = Slurp(dir_ / "metrics.json");
  EXPECT_NE(m.find("\"chamfer_mm\""), std::string::npos);
  EXPECT_NE(m.find("\"model_type\": \"cylinder\""), std::string::npos);
  EXPECT_NE(m.find("\"model_type\": \"box\""), std::string::npos);
}

// The pre-processing options: with MLS and the veiling-point filter the box and the can are still a
// box and a cylinder; an angle out of range is refused by name, with no model left.
TEST_F(cli_EndToEnd, ModelWithMlsAndJumpEdgeFilter) {
  ASSERT_EQ(S2g("scan tabletop/box_can --seed 2 -o scan.pcd").status, 0);
  const Ran mr = S2g("model scan.pcd -o model --mls --jump-edge-deg 10");
  ASSERT_EQ(mr.status, 0) << mr.err;
  const std::string w = Slurp(dir_ / "model" / "world.json");
  EXPECT_NE(w.find("\"type\": \"box\""), std::string::npos);
  EXPECT_NE(w.find("\"type\": \"cylinder\""), std::string::npos);
  const Ran bad = S2g("model scan.pcd -o bad --jump-edge-deg 95");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--jump-edge-deg"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

// An empty cloud, one of NaNs only and one of a single point: exit 2, the file and what is missing
// named, no model folder left.
// An ascii PCD of n copies of `point` ("x y z"), with `fields`/`types` for other layouts.
std::string AsciiPcd(int n, const std::string& point, const std::string& fields = "x y z", const std::string& types = "F F F",
                     const std::string& viewpoint = "0 0 0 1 0 0 0") {
  std::string size, count;
  for (std::size_t k = 0, words = 1 + std::count(fields.begin(), fields.end(), ' '); k < words; ++k) size += " 4", count += " 1";
  std::string s = "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE" + size + "\nTYPE " + types + "\nCOUNT" + count +
                  "\nWIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT " + viewpoint + "\nPOINTS " + std::to_string(n) + "\nDATA ascii\n";
  for (int i = 0; i < n; ++i) s += point + "\n";
  return s;
}

// Valid clouds that hold no scene (issue 10): an empty model with the reason, exit 0, and nothing on
// stderr (no library's console lines); the empty model reads back, and grasping it plans nothing.
TEST_F(cli_EndToEnd, ModelOfACloudWithNoSceneIsEmptyWithTheReason) {
  Write("empty.pcd", AsciiPcd(0, ""));
  Write("nan.pcd", AsciiPcd(50, "nan nan nan"));
  Write("one.pcd", AsciiPcd(1, "0.1 0.2 1.0"));
  Write("same.pcd", AsciiPcd(500, "0.1 0.2 1.0"));  // 500 duplicates of one point
  const std::pair<const char*, const char*> cases[] = {
      {"empty.pcd", "the scan has only 0 points with a return (at least 100 are needed)"},
      {"nan.pcd", "the scan has only 0 points with a return (at least 100 are needed)"},
      {"one.pcd", "the scan has only 1 point with a return (at least 100 are needed)"},
      {"same.pcd", "no plane holds 5% of the points, so up cannot be detected (give --up)"},
      {"same.pcd --up 0 0 1", "no support plane within 15 deg of up (given) holds 5% of the points"}};
  for (const auto& [args, reason] : cases) {
    const Ran r = S2g(std::string("model ") + args + " -o model");
    EXPECT_EQ(r.status, 0) << args << ": " << r.err;
    EXPECT_EQ(r.err, "") << args;
    EXPECT_NE(r.out.find(std::string(": empty, ") + reason), std::string::npos) << r.out;
    const std::string world = Slurp(dir_ / "model" / "world.json");
    EXPECT_NE(world.find(std::string("\"empty_reason\": \"") + reason), std::string::npos) << world;
    EXPECT_NE(world.find("\"objects\": []"), std::string::npos) << world;
    EXPECT_NE(Slurp(dir_ / "model" / "segments.pcd").find("\nPOINTS "), std::string::npos);
  }
  ASSERT_EQ(S2g("model empty.pcd -o model").status, 0);
  const Ran g = S2g("grasp model/world.json --scene tabletop/box_can -o grasps.json");
  EXPECT_EQ(g.status, 0) << g.err;
  EXPECT_EQ(g.err, "");
}

// Bad seed files (issue 10): unknown keys with the nearest valid one, wrong YAML types, collinear or
// coincident seeds; one line with file, line and field, exit 2, no model.
TEST_F(cli_EndToEnd, BadSeedFilesNameFileLineAndField) {
  Write("scan.pcd", AsciiPcd(200, "0.1 0.2 1.0"));
  const std::pair<const char*, const char*> cases[] = {
      {"operations:\n  - {op: plane, id: f, sead: [0, 0, 1]}\n", "seeds.yaml:2: operations[0] (plane 'f'): unknown key 'sead' (did you mean 'seed'?"},
      {"operations:\n  - {op: plane, id: f, seed: 5}\n", "seeds.yaml:2: operations[0] (plane 'f').seed: expected a list of 3 numbers"},
      {"operations: {op: plane}\n", "seeds.yaml:1: operations"},
      {"operations:\n  - {op: plane, id: f, seeds: [[0, 0, 1], [0.1, 0, 1], [0.2, 0, 1]]}\n", "collinear"},
      {"operations:\n  - {op: plane, id: f, seeds: [[0, 0, 1], [0, 0, 1], [0, 0.1, 1]]}\n", "coincide"},
      {"operations:\n  - {op: cylinder, id: c, seeds: [[0, 0, 1], [0, 0, 1.1], [0, 0, 1.05], [0, 0, 1.07]]}\n", "collinear"}};
  for (const auto& [yaml, says] : cases) {
    Write("seeds.yaml", yaml);
    const Ran r = S2g("model scan.pcd --seeds seeds.yaml -o model");
    EXPECT_EQ(r.status, 2) << yaml;
    EXPECT_NE(r.err.find(says), std::string::npos) << "expected '" << says << "' in: " << r.err;
    EXPECT_NE(r.err.find("seeds.yaml:"), std::string::npos) << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    ExpectOnly({"scan.pcd", "seeds.yaml"});
  }
}

// Clouds that cannot be scans (issue 10): one line naming the file, the point and the field and the
// rule, exit 2, no model folder.
TEST_F(cli_EndToEnd, ImpossibleCloudValuesNameThePointAndField) {
  struct Case {
    std::string pcd, says;
  };
  const Case cases[] = {
      {AsciiPcd(3, "0.1 inf 1"), "point 0 at line 12: y = inf; a coordinate must be finite and within 1000 m of the origin, or NaN for no return"},
      {AsciiPcd(3, "-inf 0 1"), "point 0 at line 12: x = -inf; a coordinate must be finite"},
      {AsciiPcd(3, "0 0 1e6"), "point 0 at line 12: z = 1e+06; a coordinate must be finite and within 1000 m"},
      {AsciiPcd(3, "1 2 3", "x y z", "U F F"), "PCD field 'x' is of type U4; coordinates must be floating point (TYPE F, SIZE 4 or 8)"},
      {AsciiPcd(3, "0 0 1 -1", "x y z view", "F F F I"), "point 0 at line 12: view = -1; a view must be a whole number from 0 to 4294967295"},
      {AsciiPcd(3, "0 0 1 1.5", "x y z part", "F F F F"), "point 0 at line 12: part = 1.5; a part must be a whole number"},
      {AsciiPcd(3, "0 0 1 0 5 0", "x y z normal_x normal_y normal_z", "F F F F F F"),
       "point 0 at line 12: normal_y = 5; a normal's component must be within [-1, 1], or NaN"},
      {AsciiPcd(3, "0 0 1", "x y z", "F F F", "0 0 inf 1 0 0 0"), "VIEWPOINT must be a position within 1000 m of the origin and a unit quaternion"},
      {AsciiPcd(3, "0 0 1", "x y z", "F F F", "0 0 0 0 0 0 0"), "VIEWPOINT must be a position within 1000 m of the origin and a unit quaternion"},
      {"", "empty file (0 bytes)"}};
  for (const Case& c : cases) {
    Write("bad.pcd", c.pcd);
    const Ran r = S2g("model bad.pcd -o model");
    EXPECT_EQ(r.status, 2) << c.says;
    EXPECT_NE(r.err.find("bad.pcd: " + c.says), std::string::npos) << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    ExpectOnly({"bad.pcd"});
  }
}

// Noise multipliers: the sensor's noise magnitudes scaled (the sidecar says so, the other parameters
// unchanged), the trial its own artifact folder and key, the model error growing with the noise, and
// the report's error plot against it. A negative multiplier is refused by name.
TEST_F(cli_EndToEnd, NoiseMultipliersScaleTheSensorsSigmas) {
  const Ran r = RunTinyExperiment("noisy", "noise: [1, 4]\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path trials = dir_ / "out" / "trials" / "tabletop_box_can";
  const auto param = [&](const fs::path& trial, const std::string& key) {
    const Ran p = RunShell("python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))[\"sensor\"][\"parameters\"][sys.argv[2]])' '" +
                               (trial / "scan.json").string() + "' " + key,
                           dir_);
    return p.status == 0 ? std::stod(p.out) : std::nan("");
  };
  EXPECT_DOUBLE_EQ(param(trials / "kinect_v1_seed4", "axial_a_m"), 0.0012);
  EXPECT_DOUBLE_EQ(param(trials / "kinect_v1_noise4_seed4", "axial_a_m"), 4 * 0.0012);
  EXPECT_DOUBLE_EQ(param(trials / "kinect_v1_noise4_seed4", "lateral_a_px"), 4 * 0.8);
  EXPECT_DOUBLE_EQ(param(trials / "kinect_v1_noise4_seed4", "max_noise_incidence_deg"), 75.0);  // not a magnitude
  EXPECT_EQ(SqlRows(dir_ / "out" / "results.sqlite", "SELECT noise FROM trials ORDER BY trial_id"), "1.0\n4.0\n");
  const int worse = SqlInt(dir_ / "out" / "results.sqlite",
                           "SELECT (SELECT value FROM measurements WHERE trial_id = 1 AND metric = 'mean_chamfer') > "
                           "(SELECT value FROM measurements WHERE trial_id = 0 AND metric = 'mean_chamfer')");
  EXPECT_EQ(worse, 1);
  const std::string svg = Slurp(dir_ / "out" / "report" / "img" / "plot_error.svg");
  EXPECT_NE(svg.find("Model error against sensor noise"), std::string::npos);
  EXPECT_NE(svg.find(">noise x4<"), std::string::npos);
}

// On a terminal (here a pseudo-terminal by util-linux's script), each finished trial's line is printed
// above one bar redrawn in place with the count and the time left; the last redraw ends the line.
TEST_F(cli_EndToEnd, ProgressOnATerminalIsOneRedrawnBarWithTimeLeft) {
  Write("exp.yaml", "name: tty\nscenes: [tabletop/box_can]\nseeds: [4, 5]\ngrasps_per_object: 1\nmetric_samples: 2000\n");
  const Ran r = RunShell("script -qec \"'" + std::string(S2G_BINARY) + "' run exp.yaml -o out --no-report --threads 1\" /dev/null", dir_);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string clear = "\r\033[K";
  ASSERT_EQ(Count(r.out, clear), 2) << r.out;
  const std::size_t first = r.out.find(clear), second = r.out.find(clear, first + 1);
  const std::string one = r.out.substr(first, second - first), two = r.out.substr(second);
  EXPECT_NE(one.find(clear + "tabletop/box_can kinect_v1 seed 4: "), std::string::npos) << one;
  EXPECT_NE(one.find("[" + std::string(15, '#') + std::string(15, '.') + "] 1/2, "), std::string::npos) << one;
  EXPECT_NE(one.find(" s left"), std::string::npos) << one;
  EXPECT_EQ(one.find("[1/2]"), std::string::npos) << "a plain line on a terminal: " << one;
  EXPECT_NE(two.find(clear + "tabletop/box_can kinect_v1 seed 5: "), std::string::npos) << two;
  EXPECT_NE(two.find("[" + std::string(30, '#') + "] 2/2, "), std::string::npos) << two;
  EXPECT_NE(two.find("about 0 s left\r\n"), std::string::npos) << two;  // the pty turns \n into \r\n
}

// Grippers are a dimension of the sweep, the grasp trials' settings come from the experiment file,
// and the report plots success per gripper.
TEST_F(cli_EndToEnd, GrippersAreATrialDimensionWithTheExperimentsGraspSettings) {
  const Ran r = RunTinyExperiment("grippers", "grippers: [panda, robotiq_2f85]\ngrasp: {friction: 0.8, placement_noise_m: 0.002}\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path db = dir_ / "out" / "results.sqlite";
  EXPECT_EQ(SqlRows(db, "SELECT gripper, artifacts FROM trials ORDER BY trial_id"),
            "panda|trials/tabletop_box_can/kinect_v1_seed4\nrobotiq_2f85|trials/tabletop_box_can/kinect_v1_seed4_robotiq_2f85\n");
  EXPECT_EQ(SqlRows(db, "SELECT json_extract(config_json, '$.grippers'), json_extract(config_json, '$.grasp.friction'), "
                        "json_extract(config_json, '$.grasp.placement_noise_m'), json_extract(config_json, '$.grasp.lift_m') FROM runs"),
            "[\"panda\",\"robotiq_2f85\"]|0.8|0.002|0.1\n");
  // Both grippers planned on the same model and executed grasps on the ground truth.
  EXPECT_EQ(SqlInt(db, "SELECT COUNT(DISTINCT trial_id) FROM grasps"), 2);
  const std::string svg = Slurp(dir_ / "out" / "report" / "img" / "plot_success_by_method.svg");
  EXPECT_NE(svg.find(">panda<"), std::string::npos) << svg;
  EXPECT_NE(svg.find(">robotiq_2f85<"), std::string::npos) << svg;
  const std::string md = Slurp(dir_ / "out" / "report" / "summary.md");
  EXPECT_NE(md.find("| tabletop/box_can | can | autonomous | robotiq_2f85 | cylinder |"), std::string::npos) << md;
}

// A bad value in an experiment file is named with its file, line and field and what was expected;
// exit 2, nothing written.
TEST_F(cli_EndToEnd, BadExperimentValuesNameFileLineAndField) {
  fs::create_directories(dir_ / "grippers");
  fs::copy_file(fs::path(S2G_SOURCE_DIR) / "grasp" / "grippers" / "panda.yaml", dir_ / "grippers" / "panda.yaml");
  for (const auto& [yaml, expected] : std::vector<std::pair<std::string, std::string>>{
       std::pair{"grasp: {fricton: 0.8}\n", "bad.yaml:3: grasp: unknown key 'fricton' (did you mean 'friction'?"},
        std::pair{"grasp: {friction: 3}\n", "bad.yaml:3: grasp: TrialOptions: friction must be in [0.1, 1] (got 3)"},
        std::pair{"grasp: [friction]\n", "bad.yaml:3: grasp: expected a mapping of keys"},
        std::pair{"grippers: [panda, grippers/panda.yaml]\n", "grippers 'panda' and 'grippers/panda.yaml' have one name, 'panda'"},
        std::pair{"gripper: panda\ngrippers: [panda]\n", "bad.yaml:4: grippers: give gripper or grippers, not both"},
        std::pair{"seeds: [1, -1]\n", "bad.yaml:3: seeds[1]: expected a seed, an integer from 0 to 18446744073709551615, got '-1'"},
        std::pair{"seeds: [18446744073709551616]\n", "bad.yaml:3: seeds[0]: expected a seed, an integer from 0 to 18446744073709551615"},
        std::pair{"seeds: 3\n", "bad.yaml:3: seeds: expected a list"},
        std::pair{"noise: [1, x]\n", "bad.yaml:3: noise[1]: expected a number, got 'x'"},
        std::pair{"noise: [1, -2]\n", "bad.yaml:3: noise[1]: must be >= 0, got -2"},
        std::pair{"methods: [autonomous, guessing]\n", "unknown method 'guessing'"},
        std::pair{"views: all\n", "views must be 'first' or 'scene', got 'all'"},
        std::pair{"grasps_per_object: -1\n", "bad.yaml:3: grasps_per_object: must not be negative, got -1"},
        std::pair{"metric_samples: many\n", "bad.yaml:3: metric_samples: expected an integer, got 'many'"},
        std::pair{"sensors: [[kinect_v1]]\n", "bad.yaml:3: sensors[0]: expected a non-empty string"},
        std::pair{"views: {a: 1}\n", "bad.yaml:3: views: expected a non-empty string"},
        // A name longer than the file system takes (fuzz_experiment): not there, not a crash.
        std::pair{"gripper: " + std::string(300, 'p') + "\n", "bad.yaml:3: gripper: gripper '" + std::string(300, 'p') + "': no such file nor built-in gripper"}}) {
    Write("bad.yaml", "name: bad\nscenes: [tabletop/box_can]\n" + yaml);
    const Ran b = S2g("run bad.yaml -o out2");
    EXPECT_EQ(b.status, 2) << yaml;
    EXPECT_NE(b.err.find(expected), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(dir_ / "out2"));
  }
}

// Both methods on the same scan, trial by trial, and the report's side-by-side table (issue 7).
TEST_F(cli_EndToEnd, RunComparesSupervisedWithAutonomous) {
  const Ran r = RunTinyExperiment("both", "methods: [autonomous, supervised]\n");
  ASSERT_EQ(r.status, 0) << r.err;
  // The two trials run at once; the lines come in the order they finish.
  EXPECT_NE(r.out.find("/2] tabletop/box_can kinect_v1 seed 4:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("/2] tabletop/box_can kinect_v1 seed 4 supervised:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[2/2]"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "trials" / "tabletop_box_can" / "kinect_v1_seed4_supervised" / "model" / "world.json"));
  const std::string html = Slurp(dir_ / "out" / "report" / "index.html");
  EXPECT_NE(html.find("autonomous vs supervised, per object"), std::string::npos);
  EXPECT_NE(html.find("<th scope=\"col\">autonomous fscore</th><th scope=\"col\">supervised fscore</th>"), std::string::npos);
}

// A run killed with kill -9 part-way and rerun with the same command resumes it: one run, every
// trial once, each with its rows.
TEST_F(cli_EndToEnd, KilledRunResumesWithNothingLostOrDuplicated) {
  Write("exp.yaml", "name: resume\nscenes: [tabletop/box_can]\nseeds: [1, 2, 3, 4]\ngrasps_per_object: 1\nmetric_samples: 2000\n");
  const auto count = [&](const std::string& sql) { return SqlInt(dir_ / "out" / "results.sqlite", sql); };
  const Ran started = RunShell(std::string("'") + S2G_BINARY + "' run exp.yaml -o out > first.log 2>&1 & echo $!", dir_);
  const pid_t pid = static_cast<pid_t>(std::stol(started.out));
  for (int waited = 0; waited < 2400 && count("SELECT COUNT(*) FROM trials") < 1; ++waited) usleep(50000);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  while (kill(pid, 0) == 0) usleep(10000);
  const int before = count("SELECT COUNT(*) FROM trials");
  ASSERT_GE(before, 1);
  ASSERT_LT(before, 4) << "the run finished before it was killed";
  const Ran again = S2g("run exp.yaml -o out");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find(": " + std::to_string(before) + " of 4 trials were done before"), std::string::npos) << again.out;
  EXPECT_EQ(count("SELECT COUNT(*) FROM runs"), 1);
  EXPECT_EQ(count("SELECT COUNT(*) FROM trials"), 4);
  EXPECT_EQ(count("SELECT COUNT(DISTINCT seed) FROM trials"), 4);
  EXPECT_EQ(count("SELECT COUNT(*) FROM objects"), 8);  // the box and the can of each
  // Each trial's grasp rows, once: as many as the trials' own grasp counts (a kept trial's rows stay,
  // a killed one left none). (Their key is unique in the schema, so counting distinct keys proves nothing.)
  EXPECT_EQ(count("SELECT COUNT(*) FROM grasps"),
            count("SELECT CAST(SUM(value) AS INTEGER) FROM measurements WHERE metric = 'grasp_trials'"));
  EXPECT_GT(count("SELECT COUNT(*) FROM grasps"), 0);
  EXPECT_EQ(count("SELECT COUNT(DISTINCT trial_id) FROM measurements"), 4);
  // Four stages each, in the timings' own file beside the results.
  EXPECT_EQ(SqlInt(dir_ / "out" / "results.timings.sqlite", "SELECT COUNT(*) FROM timings"), 16);
  EXPECT_EQ(count("SELECT COUNT(*) FROM sqlite_master WHERE name = 'timings'"), 0);
  // Run to the end, the same command starts a new run.
  const Ran third = S2g("run exp.yaml -o out");
  ASSERT_EQ(third.status, 0) << third.err;
  EXPECT_EQ(third.out.find("resumed"), std::string::npos);
  EXPECT_EQ(count("SELECT COUNT(*) FROM runs"), 2);
  EXPECT_EQ(count("SELECT COUNT(*) FROM trials"), 8);
}

// Sharding: the sweep run as two shards in two processes (one trial at a time) and merged equals the
// one-process run (two trials at a time): the same trials, objects, measurements (all but the
// timings, kept apart) and grasps. The merged database is reported and queried; a trial in two
// inputs, an existing output and a bad shard are refused, with nothing written.
TEST_F(cli_EndToEnd, ShardsMergeIntoTheOneProcessRun) {
  Write("exp.yaml", "name: shards\nscenes: [tabletop/box_can]\nseeds: [1, 2, 3]\ngrasps_per_object: 1\nmetric_samples: 2000\n"
                    "sensor_page_scene: tabletop/box_can\n");
  const Ran whole = S2g("run exp.yaml -o whole --threads 2 --no-report");
  ASSERT_EQ(whole.status, 0) << whole.err;
  EXPECT_FALSE(fs::exists(dir_ / "whole" / "report"));
  const Ran a = S2g("run exp.yaml -o a --shard 0/2 --threads 1 --no-report");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.out.find("3 trials, shard 0/2"), std::string::npos) << a.out;
  ASSERT_EQ(S2g("run exp.yaml -o b --shard 1/2 --threads 1 --no-report").status, 0);
  EXPECT_EQ(SqlRows(dir_ / "a" / "results.sqlite", "SELECT trial_id FROM trials ORDER BY trial_id"), "0\n2\n");
  EXPECT_EQ(SqlRows(dir_ / "b" / "results.sqlite", "SELECT trial_id FROM trials"), "1\n");
  const Ran m = S2g("merge a b -o merged");
  ASSERT_EQ(m.status, 0) << m.err;
  for (const std::string sql : {"SELECT trial_id, scene, sensor, seed, method, status, artifacts FROM trials ORDER BY trial_id",
                                "SELECT trial_id, object, gt_type, model_type FROM objects ORDER BY trial_id, object",
                                "SELECT trial_id, object, metric, unit, value FROM measurements ORDER BY trial_id, object, metric",
                                "SELECT trial_id, object, grasp_index, epsilon, success, lift_m, epsilon_on_gt, contact_error_mm, outcome "
                                "FROM grasps ORDER BY trial_id, object, grasp_index",
                                "SELECT config_hash, git_describe FROM runs"}) {
    const std::string one = SqlRows(dir_ / "whole" / "results.sqlite", sql);
    EXPECT_FALSE(one.empty()) << sql;
    EXPECT_EQ(SqlRows(dir_ / "merged" / "results.sqlite", sql), one) << sql;
  }
  EXPECT_EQ(SqlInt(dir_ / "merged" / "results.sqlite", "SELECT COUNT(*) FROM measurements"),
            SqlInt(dir_ / "whole" / "results.sqlite", "SELECT COUNT(*) FROM measurements"));
  EXPECT_GT(SqlInt(dir_ / "merged" / "results.sqlite", "SELECT COUNT(*) FROM measurements"), 100);
  EXPECT_EQ(SqlInt(dir_ / "merged" / "results.timings.sqlite", "SELECT COUNT(*) FROM timings"), 12);
  // ... which queries of the results database see (attached).
  const Ran timings = S2g("results query merged --csv --sql 'SELECT COUNT(*) AS n FROM timings'");
  EXPECT_EQ(timings.out, "n\n12\n") << timings.err;
  // The merged run reported from the database and the copied artifacts alone.
  const Ran rep = S2g("report merged -o rep --no-sensor-page");
  ASSERT_EQ(rep.status, 0) << rep.err;
  const std::string html = Slurp(dir_ / "rep" / "index.html");
  for (int seed = 1; seed <= 3; ++seed)
    EXPECT_TRUE(fs::exists(dir_ / "rep" / "img" / ("tabletop_box_can_kinect_v1_seed" + std::to_string(seed) + "_sensor.png"))) << seed;
  EXPECT_NE(html.find("3 trials, 0 failed"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "rep" / "summary.md").find("| tabletop/box_can | box | autonomous | panda | box | 3/3 |"), std::string::npos);
  // CSV of the objects' measurements: a header and the two objects of each of the three trials.
  const Ran csv = S2g("results query merged --csv --metric chamfer --metric recall_unseen");
  ASSERT_EQ(csv.status, 0) << csv.err;
  EXPECT_EQ(csv.out.rfind("scene,sensor,seed,method,object,gt_type,model_type,chamfer_mm,recall_unseen\n", 0), 0u) << csv.out;
  EXPECT_EQ(Count(csv.out, "\n"), 7) << csv.out;
  // Refused: a trial in both inputs (nothing written), an existing output, a shard out of range.
  const Ran twice = S2g("merge a a -o twice");
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("trial 0 (tabletop/box_can, kinect_v1, seed 1, autonomous) is in both"), std::string::npos) << twice.err;
  EXPECT_FALSE(fs::exists(dir_ / "twice"));
  EXPECT_EQ(S2g("merge a b -o merged").status, 2);
  const Ran bad = S2g("run exp.yaml -o c --shard 2/2");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--shard: expected i/N with 0 <= i < N"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "c"));
  const Ran no_db = S2g("report nowhere -o rep2");
  EXPECT_EQ(no_db.status, 2);
  EXPECT_NE(no_db.err.find("nowhere: no results database there"), std::string::npos) << no_db.err;
}

TEST_F(cli_EndToEnd, RunWritesDatabaseAndReport) {
  const Ran r = RunTinyExperiment("tiny", "");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("[1/1] tabletop/box_can kinect_v1 seed 4"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "results.sqlite"));
  const std::string html = Slurp(dir_ / "out" / "report" / "index.html");
  EXPECT_NE(html.find("tabletop/box_can"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report" / "img" / "tabletop_box_can_kinect_v1_seed4_sensor.png"));
  // The trial's grasp-transfer figures (those of `s2g bench grasp-transfer`'s model row): both
  // grasps held, Wilson 95% interval 0.34-1.00, mean ε on the ground truth 0.0178 and 0.7 mm from
  // the planned contacts to the pads' first touch (measured).
  EXPECT_NE(html.find("<th scope=\"col\">grasp_trials</th><th scope=\"col\">grasp_successes</th><th scope=\"col\">grasp_success_ci95_lo</th>"
                      "<th scope=\"col\">grasp_success_ci95_hi</th><th scope=\"col\">mean_epsilon_on_gt</th><th scope=\"col\">mean_contact_error_mm</th>"),
            std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">2</td><td class=\"num\">2</td><td class=\"num\">0.342</td><td class=\"num\">1.000</td>"
                      "<td class=\"num\">0.0178</td><td class=\"num\">0.66</td>"),
            std::string::npos);
  // The Markdown summary for terminals, beside the page.
  const std::string md = Slurp(dir_ / "out" / "report" / "summary.md");
  EXPECT_NE(md.find("| tabletop/box_can | can | autonomous | panda | cylinder | 1/1 | 0.91 |"), std::string::npos) << md;
  // The stages one by one reproduce the run: `s2g eval` on the trial's scan and model samples with
  // the scan's seed (its sidecar's), as `run` does with the trial's, and gives the same distances
  // (to 1e-5 relative: the model files store float vertices, `run` scores the model in memory).
  const fs::path trial = dir_ / "out" / "trials" / "tabletop_box_can" / "kinect_v1_seed4";
  const auto values = [](const std::string& json, const std::string& key) {
    std::vector<double> v;
    for (auto at = json.find("\"" + key + "\": "); at != std::string::npos; at = json.find("\"" + key + "\": ", at + 1))
      v.push_back(std::stod(json.substr(at + key.size() + 4)));
    return v;
  };
  const std::string eval_args = "eval --scene tabletop/box_can --model " + (trial / "model").string() + " --scan " +
                                (trial / "scan.pcd").string() + " --samples 5000";
  ASSERT_EQ(S2g(eval_args + " -o again.json").status, 0);
  ASSERT_EQ(S2g(eval_args + " --seed 5 -o other.json").status, 0);
  const std::string ran = Slurp(trial / "metrics.json"), again = Slurp(dir_ / "again.json"), other = Slurp(dir_ / "other.json");
  for (const std::string key : {"chamfer_mm", "hausdorff_mm"}) {
    const std::vector<double> r = values(ran, key), a = values(again, key), o = values(other, key);
    ASSERT_EQ(r.size(), 2u) << key;
    ASSERT_EQ(a.size(), r.size()) << key;
    ASSERT_EQ(o.size(), r.size()) << key;
    for (std::size_t i = 0; i < r.size(); ++i) EXPECT_NEAR(a[i], r[i], 1e-5 * r[i]) << key << " " << i;
  }
  // The volumetric IoU of each model with its ground truth (three-ray parity vote, 5000 points).
  const std::vector<double> iou = values(ran, "iou");
  ASSERT_EQ(iou.size(), 2u) << ran;
  EXPECT_NEAR(iou[0], 0.927, 0.01);  // the can (measured 0.9272: its radius 1.1 mm over)
  EXPECT_NEAR(iou[1], 0.983, 0.01);  // the box (0.9827)
  // Another seed samples other points: the Chamfer distances move by more than that.
  EXPECT_GT(std::abs(values(other, "chamfer_mm")[0] - values(ran, "chamfer_mm")[0]), 1e-3 * values(ran, "chamfer_mm")[0]);
  // The sensor page, for the experiment's sensor_page_scene, linked from index.html.
  EXPECT_NE(html.find("<a href=\"sensors.html\">"), std::string::npos);
  const std::string sensors = Slurp(dir_ / "out" / "report" / "sensors.html");
  EXPECT_NE(sensors.find("Scene box_can (tabletop/box_can)"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report" / "img" / "sensors_kinect_v1_common.png"));
  // The runs table records the code's real git revision (`git describe` of the source tree when it
  // was built; its --dirty suffix left out here) and the configuration's hash (16 hex digits).
  const Ran head = RunShell(std::string("git -C '") + S2G_SOURCE_DIR + "' describe --always --tags", dir_);
  ASSERT_EQ(head.status, 0) << head.err;
  const Ran row = RunShell("python3 -c 'import sqlite3, sys; print(\"|\".join(sqlite3.connect(sys.argv[1]).execute("
                           "\"SELECT git_describe, config_hash FROM runs\").fetchone()))' out/results.sqlite",
                           dir_);
  ASSERT_EQ(row.status, 0) << row.err;
  EXPECT_EQ(row.out.rfind(head.out.substr(0, head.out.find('\n')) + "", 0), 0u) << row.out << " vs " << head.out;
  ASSERT_NE(row.out.find('|'), std::string::npos) << row.out;
  EXPECT_EQ(row.out.size() - row.out.find('|') - 2, 16u) << row.out;  // 16 hex digits and a newline
  // A typo'd key is named with the nearest valid one, and nothing is written.
  Write("typo.yaml", "name: typo\nscenes: [tabletop/box_can]\nseedz: [1]\n");
  const Ran t = S2g("run typo.yaml -o out_typo");
  EXPECT_EQ(t.status, 2);
  EXPECT_NE(t.err.find("typo.yaml:3: unknown key 'seedz' (did you mean 'seeds'?"), std::string::npos) << t.err;
  EXPECT_FALSE(fs::exists(dir_ / "out_typo"));
  // A bad experiment file is bad input.
  Write("bad.yaml", "name: bad\nscenes: [nosuch/scene]\n");
  const Ran b = S2g("run bad.yaml -o out2");
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("nosuch/scene"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(dir_ / "out2"));
  Write("bad_page.yaml", "name: bad\nscenes: [tabletop/box_can]\nsensor_page_scene: nosuch/page\n");
  const Ran p = S2g("run bad_page.yaml -o out3");
  EXPECT_EQ(p.status, 2);
  EXPECT_NE(p.err.find("sensor_page_scene"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("nosuch/page"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(dir_ / "out3"));
}

// s2g bench fit-cylinder prints one line per method in the format (the numbers are the
// benchmark's, not checked here), and refuses impossible options.
TEST_F(cli_EndToEnd, FitCylinderBenchPrintsOneRowPerMethod) {
  const Ran r = S2g("bench fit-cylinder --trials 1 --points 1000");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* method : {"method=s2g ", "method=pcl ", "method=cgal "})
    EXPECT_NE(r.out.find(method), std::string::npos) << r.out;
  int rows = 0;
  for (std::size_t at = r.out.find("method="); at != std::string::npos; at = r.out.find("method=", at + 1)) {
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    for (const char* field : {" radius_err_mm=", " axis_err_deg=", " ms=", " failures=0"})
      EXPECT_NE(line.find(field), std::string::npos) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 5);
  const Ran bad = S2g("bench fit-cylinder --trials 0");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("trials"), std::string::npos) << bad.err;
}

TEST_F(cli_EndToEnd, SharedContractCheckerPasses) {
  const fs::path checker = fs::path(S2G_SHARED_DIR) / "tools" / "check-contracts";
  if (!fs::exists(checker)) GTEST_SKIP() << "../shared/tools/check-contracts not found beside the checkout (" << checker << ")";
  const Ran r = RunShell("python3 '" + checker.string() + "' '" + S2G_BINARY + "'", dir_);
  std::cout << r.out;
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(" 0 failed"), std::string::npos) << r.out;
}

}  // namespace
