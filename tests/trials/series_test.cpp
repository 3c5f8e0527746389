#include "planegrip/trials/series.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "planegrip/core/error.hpp"
#include "planegrip/io/trial_io.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::trials {
namespace {

using mission::TrialRecord;
using testing::TempDir;
namespace fs = std::filesystem;

TrialRecord Record(int run, long long series_seed = 1) {
  TrialRecord r;
  r.run = run;
  r.seed = mission::TrialSeed(static_cast<unsigned>(series_seed), run);
  r.terminal_state = "carried";
  r.success = true;
  return r;
}

std::string ExpectInputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(RunPool, RecordsAreKeptInTheOrderOfTheRunsWhenTheyEndOutOfOrder) {
  // Run 0 ends only after run 1 has ended: with two workers run 1's record waits for run 0's.
  std::mutex mutex;
  std::condition_variable changed;
  bool one_ended = false;
  std::vector<int> ended_order;
  const RunOne run_one = [&](int run) {
    std::unique_lock<std::mutex> lock(mutex);
    if (run == 0) changed.wait(lock, [&] { return one_ended; });
    if (run == 1) one_ended = true, changed.notify_all();
    ended_order.push_back(run);
    return Record(run);
  };
  std::vector<int> kept;
  const std::atomic<bool> stop{false};
  std::vector<std::pair<size_t, size_t>> progress;
  const PoolResult result = RunPool(
      {0, 1, 2, 3}, 2, run_one, [&](const TrialRecord& r) { kept.push_back(r.run); }, stop,
      [&](size_t ended, size_t total) { progress.emplace_back(ended, total); });
  EXPECT_TRUE(result.failure.empty()) << result.failure;
  EXPECT_EQ(result.ended, 4u);
  EXPECT_EQ(result.kept, 4u);
  ASSERT_GE(ended_order.size(), 2u);
  EXPECT_EQ(ended_order[0], 1);                     // ended first ...
  EXPECT_EQ(kept, (std::vector<int>{0, 1, 2, 3}));  // ... kept second
  ASSERT_EQ(progress.size(), 4u);
  EXPECT_EQ(progress.back(), std::make_pair(size_t{4}, size_t{4}));
  // One job: the same records in the same order.
  std::vector<int> alone;
  one_ended = true;
  RunPool(
      {0, 1, 2, 3}, 1, run_one, [&](const TrialRecord& r) { alone.push_back(r.run); }, stop);
  EXPECT_EQ(alone, kept);
}

TEST(RunPool, NoRunStartsOnceStopped) {
  std::atomic<bool> stop{true};
  int started = 0;
  const RunOne count = [&](int run) {
    ++started;
    return Record(run);
  };
  const PoolResult none = RunPool(
      {0, 1, 2}, 2, count, [](const TrialRecord&) {}, stop);
  EXPECT_EQ(started, 0);
  EXPECT_EQ(none.ended, 0u);
  // Stopped by the second run (a signal while it ran): it ends and is kept, no third starts.
  stop = false;
  std::vector<int> kept;
  const PoolResult two = RunPool(
      {0, 1, 2, 3}, 1,
      [&](int run) {
        if (run == 1) stop = true;
        return count(run);
      },
      [&](const TrialRecord& r) { kept.push_back(r.run); }, stop);
  EXPECT_EQ(kept, (std::vector<int>{0, 1}));
  EXPECT_TRUE(two.failure.empty());
}

TEST(RunPool, ARunThatThrowsOrARecordThatCannotBeKeptStopsThePoolWithItsReason) {
  const std::atomic<bool> stop{false};
  std::vector<int> kept;
  const PoolResult thrown = RunPool(
      {0, 1, 2, 3}, 1,
      [](int run) {
        if (run == 2) throw std::runtime_error("the simulator lost its model");
        return Record(run);
      },
      [&](const TrialRecord& r) { kept.push_back(r.run); }, stop);
  EXPECT_EQ(thrown.failure, "the simulator lost its model");
  EXPECT_FALSE(thrown.failure_is_input);
  EXPECT_EQ(kept, (std::vector<int>{0, 1}));  // run 3 never started
  // A full disk: the record that could not be written is not counted kept.
  const PoolResult full = RunPool(
      {0, 1, 2}, 2, [](int run) { return Record(run); },
      [](const TrialRecord& r) {
        if (r.run == 1) throw InputError("runs.csv: no space left on device");
      },
      stop);
  EXPECT_EQ(full.failure, "runs.csv: no space left on device");
  EXPECT_TRUE(full.failure_is_input);
  EXPECT_EQ(full.kept, 1u);
}

TEST(Series, ShardsAreIOfNAndNothingElse) {
  const Shard s = ParseShard("3/8");
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 8);
  for (const char* bad : {"8/8", "1/0", "-1/4", "1/4 ", "a/b", "1/1000000", "1"}) {
    EXPECT_NE(ExpectInputError([&] { ParseShard(bad); }).find("--shard"), std::string::npos) << bad;
  }
}

TEST(Series, SeriesJsonReadsBackWhatWasWrittenAndOlderSeriesTakeTheDefaults) {
  TempDir dir;
  const std::string scene = dir.Write("scene.yaml", "name: x\n");
  SeriesSpec spec;
  spec.scene_file = scene;
  spec.runs = 12;
  spec.seed = 42;
  spec.shard = "1/3";
  spec.over_link = true;
  spec.link_faults = "drop=0.01";
  spec.slip_scale = 2.5;
  spec.pose_correction = false;
  WriteSeriesJson(dir.path().string(), spec);
  const SeriesSpec back = ReadSeriesJson(dir.path().string());
  EXPECT_EQ(back.scene_file, fs::absolute(scene).string());
  EXPECT_EQ(back.scene_fnv1a, SceneFingerprint(scene));
  EXPECT_EQ(back.runs, 12);
  EXPECT_EQ(back.seed, 42);
  EXPECT_EQ(back.shard, "1/3");
  EXPECT_TRUE(back.over_link);
  EXPECT_EQ(back.link_faults, "drop=0.01");
  EXPECT_EQ(back.slip_scale, 2.5);
  EXPECT_FALSE(back.pose_correction);
  EXPECT_TRUE(back.pregrip_view);
  // The scene's bytes, not its name: one byte more is another fingerprint.
  const std::string before = SceneFingerprint(scene);
  dir.Write("scene.yaml", "name: x\n\n");
  EXPECT_NE(SceneFingerprint(scene), before);
  // A series begun before slip_scale and the mission switches.
  nlohmann::json old = nlohmann::json::parse(std::ifstream(dir.File("series.json")));
  old.erase("slip_scale"), old.erase("pose_correction"), old.erase("pregrip_view");
  dir.Write("series.json", old.dump());
  const SeriesSpec older = ReadSeriesJson(dir.path().string());
  EXPECT_EQ(older.slip_scale, 1.0);
  EXPECT_TRUE(older.pose_correction);
  // Not a series: named.
  dir.Write("series.json", "{\"scene\": 3}");
  EXPECT_NE(ExpectInputError([&] {
              ReadSeriesJson(dir.path().string());
            }).find("series.json: not a series.json of planegrip trials"),
            std::string::npos);
}

// Two shards of a series of 5 runs, written as `trials --shard` writes them.
struct TwoShards {
  TempDir dir;
  std::string a = dir.File("a"), b = dir.File("b");
  TwoShards() {
    const std::string scene = dir.Write("scene.yaml", "name: x\n");
    for (int i = 0; i < 2; ++i) {
      const std::string at = i == 0 ? a : b;
      fs::create_directories(at);
      SeriesSpec spec;
      spec.scene_file = scene;
      spec.runs = 5;
      spec.shard = std::to_string(i) + "/2";
      WriteSeriesJson(at, spec);
      std::vector<TrialRecord> records;
      for (int run : mission::ShardRuns(5, i, 2)) records.push_back(Record(run));
      io::WriteRunsCsv(at + "/runs.csv", records);
    }
  }
};

TEST(MergeShards, TwoWholeShardsAreOneSeries) {
  const TwoShards shards;
  const MergedSeries merged = MergeShards({shards.b, shards.a});
  ASSERT_EQ(merged.records.size(), 5u);
  std::vector<int> runs;
  for (const TrialRecord& r : merged.records) runs.push_back(r.run);
  std::sort(runs.begin(), runs.end());
  EXPECT_EQ(runs, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(merged.spec.shard, "1/2");  // the first directory's
}

TEST(MergeShards, RefusesByNameWhatIsNotOneWholeSeries) {
  const auto refused = [](const std::vector<std::string>& dirs) {
    return ExpectInputError([&] { MergeShards(dirs); });
  };
  {  // a shard missing
    const TwoShards s;
    EXPECT_NE(refused({s.a}).find("shard 1/2 is missing"), std::string::npos);
  }
  {  // a shard twice
    const TwoShards s;
    EXPECT_NE(refused({s.a, s.a}).find("shard 0/2 is also"), std::string::npos);
  }
  {  // another seed
    const TwoShards s;
    nlohmann::json j = nlohmann::json::parse(std::ifstream(s.b + "/series.json"));
    j["seed"] = 7;
    std::ofstream(s.b + "/series.json") << j.dump();
    const std::string why = refused({s.a, s.b});
    EXPECT_NE(why.find("seed '7' differs from '1'"), std::string::npos) << why;
    EXPECT_NE(why.find("not shards of one series"), std::string::npos) << why;
  }
  {  // a row with another run's seed
    const TwoShards s;
    std::vector<TrialRecord> rows = io::ReadRunsCsv(s.b + "/runs.csv");
    rows[0].seed += 1;
    io::WriteRunsCsv(s.b + "/runs.csv", rows);
    EXPECT_NE(refused({s.a, s.b}).find("not the series' seed for it"), std::string::npos);
  }
  {  // a row of the other shard's
    const TwoShards s;
    std::vector<TrialRecord> rows = io::ReadRunsCsv(s.b + "/runs.csv");
    rows.push_back(Record(0));
    io::WriteRunsCsv(s.b + "/runs.csv", rows);
    EXPECT_NE(refused({s.a, s.b}).find("run 0 is not one of shard 1/2's runs"), std::string::npos);
  }
  {  // an incomplete shard: how to complete it is said
    const TwoShards s;
    std::vector<TrialRecord> rows = io::ReadRunsCsv(s.a + "/runs.csv");
    rows.pop_back();
    io::WriteRunsCsv(s.a + "/runs.csv", rows);
    const std::string why = refused({s.a, s.b});
    EXPECT_NE(why.find("holds 2 of its 3 runs; complete it with planegrip trials --resume"),
              std::string::npos)
        << why;
  }
}

TEST(WriteSeriesOutputs, RunsInOrderTheSummaryAndBothFigures) {
  TempDir dir;
  std::vector<TrialRecord> records = {Record(2), Record(0), Record(1)};
  records[1].terminal_state = "not_lifted", records[1].success = false;
  SeriesSpec spec;
  spec.slip_scale = 3.0;
  const mission::TrialSummary summary =
      WriteSeriesOutputs(dir.path().string(), records, spec, true);
  EXPECT_EQ(summary.runs, 3);
  EXPECT_EQ(summary.successes, 2);
  const std::vector<TrialRecord> back = io::ReadRunsCsv(dir.File("runs.csv"));
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(back[i].run, i);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir.File("summary.json")));
  EXPECT_TRUE(j.at("interrupted").get<bool>());
  EXPECT_EQ(j.at("slip_scale").get<double>(), 3.0);
  for (const char* f : {"fig13_plane_centres.png", "fig13_plane_centres.svg", "fig14_positions.png",
                        "fig14_positions.svg"}) {
    EXPECT_GT(fs::file_size(dir.File(f)), 100u) << f;
  }
}

}  // namespace
}  // namespace planegrip::trials
