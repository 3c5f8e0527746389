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
  EXPECT_NE(TrialSeed(7, 3), TrialSeed(8, 3));
  // Neighbouring runs get unrelated seeds: on average half of the 32 bits differ.
  double differing = 0.0;
  for (int run = 0; run < 1000; ++run) {
    differing += __builtin_popcount(TrialSeed(7, run) ^ TrialSeed(7, run + 1));
  }
  EXPECT_NEAR(differing / 1000.0, 16.0, 1.0);
}

TEST(ShardRuns, SplitsTheRunsIntoDisjointSlicesThatCoverThemAll) {
  std::set<int> all;
  for (int shard = 0; shard < 3; ++shard) {
    for (int run : ShardRuns(10, shard, 3)) EXPECT_TRUE(all.insert(run).second) << run;
  }
  EXPECT_EQ(all.size(), 10u);
  EXPECT_EQ(ShardRuns(10, 0, 1).size(), 10u);
}

TrialRecord Record(int run, const std::string& state, bool reached, double width, double grip,
                   double compute) {
  TrialRecord r;
  r.run = run;
  r.seed = static_cast<unsigned>(run + 1);
  r.terminal_state = state;
  r.success = state == "carried";
  r.reached_grip_pose = reached;
  r.width_error_mm = width;
  r.grip_position_error_mm = grip;
  r.compute_ms = compute;
  for (auto& row : r.plane_centre_error_mm) row.fill(std::nan(""));
  return r;
}

TEST(MakeTrialRecord, TheGripPositionErrorIsAtTheGripPoseNotAfterTheCarry) {
  // A run whose object slipped during the carry: the base had driven on, and the report's
  // final pose is where it stopped. The error at R is the belief on arriving at R.
  MissionReport report;
  report.state = MissionState::kObjectSlipped;
  report.grip_pose_believed = {{0.30, 0.01}, 0.0};
  report.final_pose_believed = {{1.20, 0.01}, 0.0};
  TrialTruth truth;
  truth.grip_pose = {{0.30, 0.0}, 0.0};
  const TrialRecord r = MakeTrialRecord(0, 1, report, truth);
  EXPECT_TRUE(r.reached_grip_pose);
  EXPECT_NEAR(r.grip_position_error_mm, 10.0, 1e-9);
}

TEST(MakeTrialRecord, GivesTheMeasuredMassTheRiseAndTheSqueezeLinesOffsetWhereThereAreAny) {
  MissionReport report;
  report.state = MissionState::kTooHeavy;
  report.grip.status = planning::GripStatus::kOk;
  report.grip.squeeze_line_offset_m = 0.0015;
  report.manipulation.lift_judgement = "hands rose 20 / 22 mm of 60";
  report.manipulation.measured_mass_kg = 8.3;
  report.manipulation.lift_rise_m = {0.022, 0.020};
  const TrialRecord r = MakeTrialRecord(0, 1, report, TrialTruth{});
  EXPECT_DOUBLE_EQ(r.measured_mass_kg, 8.3);
  EXPECT_NEAR(r.lift_rise_mm, 20.0, 1e-9);  // the lower hand's
  EXPECT_NEAR(r.squeeze_line_offset_mm, 1.5, 1e-9);
  // A mission that never lifted, nor planned a grip, has none of them.
  MissionReport refused;
  refused.state = MissionState::kNoGrippablePair;
  const TrialRecord none = MakeTrialRecord(0, 1, refused, TrialTruth{});
  EXPECT_TRUE(std::isnan(none.measured_mass_kg));
  EXPECT_TRUE(std::isnan(none.lift_rise_mm));
  EXPECT_TRUE(std::isnan(none.squeeze_line_offset_mm));
}

// The robot's word against the judge's: carried and held is a success, carried and not held
// a false carry (a failure, counted), any other end neither.
TEST(MakeTrialRecord, ACarryTheJudgeDeniesIsAFalseCarry) {
  const struct {
    MissionState state;
    bool held, success, false_carry;
  } cases[] = {{MissionState::kCarried, true, true, false},
               {MissionState::kCarried, false, false, true},
               {MissionState::kObjectSlipped, true, false, false},
               {MissionState::kObjectSlipped, false, false, false}};
  std::vector<TrialRecord> records;
  for (const auto& c : cases) {
    MissionReport report;
    report.state = c.state;
    TrialTruth truth;
    truth.carried = c.held;
    records.push_back(MakeTrialRecord(static_cast<int>(records.size()), 1, report, truth));
    EXPECT_EQ(records.back().success, c.success) << to_string(c.state) << c.held;
    EXPECT_EQ(records.back().false_carry, c.false_carry) << to_string(c.state) << c.held;
  }
  const TrialSummary summary = Summarize(records);
  EXPECT_EQ(summary.successes, 1);
  EXPECT_EQ(summary.false_carries, 1);
}

TEST(Summarize, CountsAndAveragesTheRuns) {
  std::vector<TrialRecord> records = {Record(0, "carried", true, 2.0, 6.0, 1.5),
                                      Record(1, "object_slipped", true, 4.0, 10.0, 2.5),
                                      Record(2, "no_object_in_view", false, 0.0, 0.0, 1.0)};
  records[0].plane_centre_error_mm[1][2] = 8.0;  // left face, seen from Q
  records[1].plane_centre_error_mm[1][2] = 12.0;
  const TrialSummary dut = Summarize(records);
  EXPECT_EQ(dut.runs, 3);
  EXPECT_EQ(dut.reached_grip_pose, 2);
  EXPECT_EQ(dut.successes, 1);
  EXPECT_DOUBLE_EQ(dut.width_error_mm.mean, 3.0);  // the run that saw nothing is left out
  EXPECT_NEAR(dut.width_error_mm.std, std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(dut.grip_position_error_mm.mean, 8.0);
  EXPECT_EQ(dut.compute_ms.count, 3);
  EXPECT_DOUBLE_EQ(dut.plane_centre_error_mm[1][2].mean, 10.0);
  EXPECT_EQ(dut.plane_centre_error_mm[1][2].count, 2);
  EXPECT_EQ(dut.plane_centre_error_mm[0][0].count, 0);  // never detected: no figure
  const std::vector<std::pair<std::string, int>> states = {
      {"carried", 1}, {"no_object_in_view", 1}, {"object_slipped", 1}};
  EXPECT_EQ(dut.terminal_states, states);
}

TEST(RunsCsv, RoundTripsAndRejectsOtherFiles) {
  testing::TempDir dir;
  std::vector<TrialRecord> records = {Record(4, "carried", true, 2.25, 6.5, 1.75)};
  records[0].seed = 123456789u;
  records[0].observation_p_error_mm = 5.125;
  records[0].lift_clearance_mm = 52.5;
  records[0].plane_centre_error_mm[0][0] = 3.5;
  records[0].friction_margin_deg = 18.25;
  records[0].measured_mass_kg = 0.4125;
  records[0].lift_rise_mm = 58.5;
  io::WriteRunsCsv(dir.File("runs.csv"), records);
  const std::vector<TrialRecord> back = io::ReadRunsCsv(dir.File("runs.csv"));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].run, 4);
  EXPECT_EQ(back[0].seed, 123456789u);
  EXPECT_EQ(back[0].terminal_state, "carried");
  EXPECT_TRUE(back[0].success);
  EXPECT_TRUE(back[0].reached_grip_pose);
  EXPECT_DOUBLE_EQ(back[0].observation_p_error_mm, 5.125);
  EXPECT_DOUBLE_EQ(back[0].lift_clearance_mm, 52.5);
  EXPECT_DOUBLE_EQ(back[0].compute_ms, 1.75);
  EXPECT_DOUBLE_EQ(back[0].plane_centre_error_mm[0][0], 3.5);
  EXPECT_DOUBLE_EQ(back[0].friction_margin_deg, 18.25);
  EXPECT_DOUBLE_EQ(back[0].measured_mass_kg, 0.4125);
  EXPECT_DOUBLE_EQ(back[0].lift_rise_mm, 58.5);
  EXPECT_TRUE(std::isnan(back[0].squeeze_line_offset_mm));  // empty stays empty
  // The summary takes the margin over the runs with a grip plan only.
  std::vector<TrialRecord> two = back;
  two.push_back(Record(5, "no_grippable_pair", false, 1.0, 0.0, 1.0));
  EXPECT_EQ(Summarize(two).friction_margin_deg.count, 1);
  EXPECT_DOUBLE_EQ(Summarize(two).friction_margin_deg.mean, 18.25);
  EXPECT_TRUE(std::isnan(back[0].plane_centre_error_mm[2][2]));  // not detected stays so
  EXPECT_THROW(io::ReadRunsCsv(dir.Write("other.csv", "a,b\n1,2\n")), InputError);
  // The flags against the state: a false carry is a carried run the judge denied (never a
  // success too, never another state); a carried run is one or the other.
  const auto with_flags = [&](const std::string& state, bool success, bool false_carry,
                              bool reached) {
    std::vector<TrialRecord> one = {Record(1, state, reached, 1.0, 1.0, 1.0)};
    one[0].success = success;
    one[0].false_carry = false_carry;
    io::WriteRunsCsv(dir.File("flags.csv"), one);
    return dir.File("flags.csv");
  };
  for (const bool reached : {false, true}) {
    EXPECT_TRUE(io::ReadRunsCsv(with_flags("carried", false, true, reached))[0].false_carry);
    EXPECT_TRUE(io::ReadRunsCsv(with_flags("carried", true, false, reached))[0].success);
    EXPECT_THROW(io::ReadRunsCsv(with_flags("carried", true, true, reached)), InputError);
    EXPECT_THROW(io::ReadRunsCsv(with_flags("no_contact", false, true, reached)), InputError);
    EXPECT_THROW(io::ReadRunsCsv(with_flags("carried", false, false, reached)), InputError);
    EXPECT_THROW(io::ReadRunsCsv(with_flags("object_slipped", true, false, reached)), InputError);
  }
  std::string text =
      "run,seed,terminal_state,success,reached_grip_pose,width_error_mm,"
      "height_error_mm,observation_p_error_mm,observation_q_error_mm,"
      "grip_position_error_mm,compute_ms\n1,2,x,0,1,a,b,c,d,e,f\n";
  EXPECT_THROW(io::ReadRunsCsv(dir.Write("bad.csv", text)), InputError);
}

}  // namespace
}  // namespace planegrip::mission
