#include "planegrip/mission/trials.hpp"

#include <gtest/gtest.h>

#include <set>

#include "planegrip/core/error.hpp"
#include "planegrip/io/trial_io.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::mission {
namespace {

TEST(TrialSeed, IsDistinctPerRunAndReproducible) {
  std::set<unsigned> seeds;
  for (int run = 0; run < 10000; ++run) seeds.insert(TrialSeed(7, run));
  EXPECT_EQ(seeds.size(), 10000u);
  EXPECT_EQ(TrialSeed(7, 3), TrialSeed(7, 3));
  EXPECT_NE(TrialSeed(7, 3), TrialSeed(8, 3));
}

TEST(ShardRuns, SplitsTheRunsIntoDisjointSlicesThatCoverThemAll) {
  std::set<int> all;
  for (int shard = 0; shard < 3; ++shard) {
    for (int run : ShardRuns(10, shard, 3)) EXPECT_TRUE(all.insert(run).second) << run;
  }
  EXPECT_EQ(all.size(), 10u);
  EXPECT_EQ(ShardRuns(10, 0, 1).size(), 10u);
}

TEST(Summarize, CountsAndAveragesTheRuns) {
  std::vector<TrialRecord> records(3);
  records[0] = {0, 1, "at_grip_pose", false, true, 2.0, -1.0, 5.0, 7.0, 6.0, 1.5};
  records[1] = {1, 2, "at_grip_pose", false, true, 4.0, 1.0, 3.0, 9.0, 10.0, 2.5};
  records[2] = {2, 3, "no_object_in_view", false, false, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0};
  const TrialSummary dut = Summarize(records);
  EXPECT_EQ(dut.runs, 3);
  EXPECT_EQ(dut.reached_grip_pose, 2);
  EXPECT_EQ(dut.successes, 0);
  EXPECT_DOUBLE_EQ(dut.width_error_mm.mean, 3.0);  // the run that saw nothing is left out
  EXPECT_NEAR(dut.width_error_mm.std, std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(dut.grip_position_error_mm.mean, 8.0);
  EXPECT_EQ(dut.compute_ms.count, 3);
}

TEST(RunsCsv, RoundTripsAndRejectsOtherFiles) {
  testing::TempDir dir;
  const std::vector<TrialRecord> records = {
      {4, 123456789u, "at_grip_pose", false, true, 2.25, -0.5, 5.125, 7.0, 6.5, 1.75}};
  io::WriteRunsCsv(dir.File("runs.csv"), records);
  const std::vector<TrialRecord> back = io::ReadRunsCsv(dir.File("runs.csv"));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].run, 4);
  EXPECT_EQ(back[0].seed, 123456789u);
  EXPECT_EQ(back[0].terminal_state, "at_grip_pose");
  EXPECT_TRUE(back[0].reached_grip_pose);
  EXPECT_DOUBLE_EQ(back[0].observation_p_error_mm, 5.125);
  EXPECT_THROW(io::ReadRunsCsv(dir.Write("other.csv", "a,b\n1,2\n")), InputError);
  std::string text = "run,seed,terminal_state,success,reached_grip_pose,width_error_mm,"
                     "height_error_mm,observation_p_error_mm,observation_q_error_mm,"
                     "grip_position_error_mm,compute_ms\n1,2,x,0,1,a,b,c,d,e,f\n";
  EXPECT_THROW(io::ReadRunsCsv(dir.Write("bad.csv", text)), InputError);
}

}  // namespace
}  // namespace planegrip::mission
