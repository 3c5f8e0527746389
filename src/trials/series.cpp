#include "planegrip/trials/series.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "planegrip/core/error.hpp"
#include "planegrip/io/figures.hpp"
#include "planegrip/io/file_bytes.hpp"
#include "planegrip/io/plane_writers.hpp"
#include "planegrip/io/trial_io.hpp"

namespace planegrip::trials {
namespace {
namespace fs = std::filesystem;
}  // namespace

Shard ParseShard(const std::string& text) {
  static const std::regex kShard(R"(([0-9]{1,6})/([0-9]{1,6}))");
  std::smatch m;
  if (std::regex_match(text, m, kShard)) {
    const Shard shard{std::stoi(m[1]), std::stoi(m[2])};
    if (shard.count >= 1 && shard.count <= 100000 && shard.index < shard.count) return shard;
  }
  throw InputError("--shard: expected i/n with 0 <= i < n <= 100000, not '" + text + "'");
}

std::string SceneFingerprint(const std::string& scene_file) {
  uint64_t hash = 1469598103934665603ull;
  for (uint8_t byte : io::ReadFileBytes(scene_file, 1 << 20)) {
    hash = (hash ^ byte) * 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

void WriteSeriesJson(const std::string& dir, SeriesSpec spec) {
  spec.scene_fnv1a = SceneFingerprint(spec.scene_file);
  io::WriteJson((fs::path(dir) / "series.json").string(),
                {{"scene", fs::absolute(spec.scene_file).string()},
                 {"scene_fnv1a", spec.scene_fnv1a},
                 {"runs", spec.runs},
                 {"seed", spec.seed},
                 {"shard", spec.shard},
                 {"robot", spec.robot_file.empty() ? "" : fs::absolute(spec.robot_file).string()},
                 {"over_link", spec.over_link},
                 {"link_faults", spec.link_faults},
                 {"slip_scale", spec.slip_scale},
                 {"pose_correction", spec.pose_correction},
                 {"pregrip_view", spec.pregrip_view}});
}

SeriesSpec ReadSeriesJson(const std::string& dir) {
  const std::string path = (fs::path(dir) / "series.json").string();
  const std::vector<uint8_t> bytes = io::ReadFileBytes(path, 1 << 20);
  const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  SeriesSpec spec;
  try {
    spec.scene_file = j.at("scene").get<std::string>();
    spec.scene_fnv1a = j.at("scene_fnv1a").get<std::string>();
    spec.runs = j.at("runs").get<int>();
    spec.seed = j.at("seed").get<long long>();
    spec.shard = j.at("shard").get<std::string>();
    spec.robot_file = j.at("robot").get<std::string>();
    spec.over_link = j.at("over_link").get<bool>();
    spec.link_faults = j.at("link_faults").get<std::string>();
    spec.slip_scale = j.value("slip_scale", 1.0);  // series begun before the option: 1
    spec.pose_correction = j.value("pose_correction", true);
    spec.pregrip_view = j.value("pregrip_view", true);
  } catch (const std::exception&) {
    throw InputError(path + ": not a series.json of planegrip trials");
  }
  return spec;
}

PoolResult RunPool(const std::vector<int>& runs, size_t jobs, const RunOne& run_one,
                   const Keep& keep, const std::atomic<bool>& stop, const Progress& progress) {
  PoolResult result;
  std::mutex mutex;
  std::map<size_t, mission::TrialRecord> finished;  // ended, waiting for the runs before them
  size_t next = 0;
  const auto worker = [&] {
    for (;;) {
      size_t k = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stop || !result.failure.empty() || next >= runs.size()) return;
        k = next++;
      }
      mission::TrialRecord record;
      try {
        record = run_one(runs[k]);
      } catch (const std::exception& e) {  // kept for the caller to report
        std::lock_guard<std::mutex> lock(mutex);
        if (result.failure.empty()) result.failure = e.what(), result.failure_is_input = false;
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      finished.emplace(k, std::move(record));
      for (auto at = finished.find(result.kept); at != finished.end();
           at = finished.find(result.kept)) {
        try {
          keep(at->second);
        } catch (const InputError& e) {  // a full disk: no run starts, the others end
          if (result.failure.empty()) result.failure = e.what();
          return;
        }
        finished.erase(at);
        ++result.kept;
      }
      ++result.ended;
      if (progress) progress(result.ended, runs.size());
    }
  };
  jobs = std::max<size_t>(1, std::min(jobs, runs.size()));
  if (jobs == 1) {
    worker();
  } else {
    std::vector<std::thread> workers;
    for (size_t j = 0; j < jobs; ++j) workers.emplace_back(worker);
    for (std::thread& w : workers) w.join();
  }
  return result;
}

MergedSeries MergeShards(const std::vector<std::string>& dirs) {
  MergedSeries merged;
  std::vector<std::string> shard_dirs;
  int shards = 0;
  for (const std::string& dir : dirs) {
    const SeriesSpec series = ReadSeriesJson(dir);
    const std::string where = (fs::path(dir) / "series.json").string();
    const Shard shard = ParseShard(series.shard);
    if (shard_dirs.empty()) {
      merged.spec = series;
      shards = shard.count;
      shard_dirs.assign(shard.count, "");
    } else {
      const SeriesSpec& first = merged.spec;
      const auto differs = [&](const char* what, const std::string& mine,
                               const std::string& theirs) {
        if (mine != theirs) {
          throw InputError(where + ": " + what + " '" + mine + "' differs from '" + theirs +
                           "' of " + dirs.front() + ": not shards of one series");
        }
      };
      const auto text = [](bool b) { return std::string(b ? "true" : "false"); };
      differs("scene", series.scene_file, first.scene_file);
      differs("scene contents (fnv1a)", series.scene_fnv1a, first.scene_fnv1a);
      differs("robot", series.robot_file, first.robot_file);
      differs("seed", std::to_string(series.seed), std::to_string(first.seed));
      differs("runs", std::to_string(series.runs), std::to_string(first.runs));
      differs("over_link", text(series.over_link), text(first.over_link));
      differs("link_faults", series.link_faults, first.link_faults);
      differs("slip_scale", std::to_string(series.slip_scale), std::to_string(first.slip_scale));
      differs("pose_correction", text(series.pose_correction), text(first.pose_correction));
      differs("pregrip_view", text(series.pregrip_view), text(first.pregrip_view));
      differs("number of shards", std::to_string(shard.count), std::to_string(shards));
    }
    if (!shard_dirs[shard.index].empty()) {
      throw InputError(where + ": shard " + series.shard + " is also " + shard_dirs[shard.index]);
    }
    shard_dirs[shard.index] = dir;
    const std::string runs_csv = (fs::path(dir) / "runs.csv").string();
    const std::vector<int> expected = mission::ShardRuns(series.runs, shard.index, shard.count);
    std::vector<bool> have(expected.size(), false);
    for (const mission::TrialRecord& r : io::ReadRunsCsv(runs_csv)) {
      const auto at = std::lower_bound(expected.begin(), expected.end(), r.run);
      if (at == expected.end() || *at != r.run) {
        throw InputError(runs_csv + ": run " + std::to_string(r.run) + " is not one of shard " +
                         series.shard + "'s runs");
      }
      const size_t k = static_cast<size_t>(at - expected.begin());
      if (have[k]) throw InputError(runs_csv + ": run " + std::to_string(r.run) + " twice");
      have[k] = true;
      if (r.seed != mission::TrialSeed(static_cast<unsigned>(series.seed), r.run)) {
        throw InputError(runs_csv + ": run " + std::to_string(r.run) + " has seed " +
                         std::to_string(r.seed) + ", not the series' seed for it");
      }
      merged.records.push_back(r);
    }
    const long done = std::count(have.begin(), have.end(), true);
    if (done != static_cast<long>(expected.size())) {
      throw InputError(runs_csv + ": shard " + series.shard + " holds " + std::to_string(done) +
                       " of its " + std::to_string(expected.size()) +
                       " runs; complete it with planegrip trials --resume " + dir);
    }
  }
  for (int i = 0; i < shards; ++i) {
    if (shard_dirs[i].empty()) {
      throw InputError("trials merge: shard " + std::to_string(i) + "/" + std::to_string(shards) +
                       " is missing");
    }
  }
  return merged;
}

mission::TrialSummary WriteSeriesOutputs(const std::string& dir,
                                         std::vector<mission::TrialRecord> records,
                                         const SeriesSpec& spec, bool interrupted) {
  std::sort(records.begin(), records.end(),
            [](const auto& a, const auto& b) { return a.run < b.run; });
  const fs::path out(dir);
  io::WriteRunsCsv((out / "runs.csv").string(), records);
  const mission::TrialSummary summary = mission::Summarize(records);
  nlohmann::json summary_json = io::TrialSummaryToJson(summary);
  summary_json["interrupted"] = interrupted;
  summary_json["slip_scale"] = spec.slip_scale;
  summary_json["pose_correction"] = spec.pose_correction;
  summary_json["pregrip_view"] = spec.pregrip_view;
  io::WriteJson((out / "summary.json").string(), summary_json);
  std::vector<io::Bar> centres;
  for (size_t f = 0; f < mission::kTrialFaces.size(); ++f) {
    for (size_t v = 0; v < mission::kTrialViews.size(); ++v) {
      const mission::MeanStd& m = summary.plane_centre_error_mm[f][v];
      if (m.count == 0) continue;
      centres.push_back({std::string(mission::kTrialFaces[f]) + "@" + mission::kTrialViews[v],
                         m.mean, m.std, m.count});
    }
  }
  io::DrawBarChart((out / "fig13_plane_centres").string(), "plane centre errors", "mm", centres);
  const auto bar = [](const char* name, const mission::MeanStd& m) {
    return io::Bar{name, m.mean, m.std, m.count};
  };
  io::DrawBarChart(
      (out / "fig14_positions").string(), "robot position errors", "mm",
      {bar("P", summary.observation_p_error_mm), bar("Q", summary.observation_q_error_mm),
       bar("R (grip)", summary.grip_position_error_mm)});
  return summary;
}

}  // namespace planegrip::trials
