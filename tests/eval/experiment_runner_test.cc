// The experiment runner's order of work (issue 10, "a 1000-trial experiment runs in constant memory").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "s2g/eval/experiment.h"
#include "temp_dir.h"

namespace s2g::eval {
namespace {

// Each worker takes the next trial of the sweep, so that when a trial ends at most threads - 1 of the
// ones before it are still running: its place is at most the count of those finished plus
// threads - 1. Then a finished trial's record waits for at most that many, and the memory of a sweep
// stays level. (Handing each worker a share of the sweep, as a parallel_for did, broke this at once:
// the second worker began at trial n / 2, and its records waited for the first half.)
TEST(eval_RunExperiment, TrialsAreTakenInSweepOrderSoThatFewRecordsWait) {
  ExperimentSpec spec;
  spec.name = "order";
  spec.scenes = {"tabletop/box_can"};
  spec.sensors = {"sr4000"};  // a small image: quick trials
  spec.seeds = {1, 2, 3, 4, 5, 6, 7, 8};
  spec.methods = {"autonomous"};
  spec.grasps_per_object = 1;
  spec.metric_samples = 500;
  ASSERT_TRUE(spec.Validate().ok()) << spec.Validate().message();
  const testing::TempDir dir("runner_order");
  for (const int threads : {1, 2}) {
    std::vector<std::size_t> places;  // sweep place of each trial, in the order they ended
    std::size_t worst_lead = 0;       // how far a trial ended ahead of the ones finished before it
    RunOptions options;
    options.threads = threads;
    const auto result = RunExperiment(spec, dir / ("threads" + std::to_string(threads)),
                                      [&](std::size_t finished, std::size_t, const TrialOutcome& o) {
                                        const std::size_t place = static_cast<std::size_t>(o.spec.seed - 1);
                                        places.push_back(place);
                                        worst_lead = std::max(worst_lead, place - std::min(place, finished));
                                      }, options);
    ASSERT_TRUE(result.status.ok()) << result.status.message();
    ASSERT_EQ(places.size(), 8u);
    EXPECT_LE(worst_lead, static_cast<std::size_t>(threads - 1)) << threads << " threads";
    std::sort(places.begin(), places.end());
    for (std::size_t k = 0; k < places.size(); ++k) EXPECT_EQ(places[k], k);
  }
}

}  // namespace
}  // namespace s2g::eval
