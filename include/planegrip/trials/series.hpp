#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "planegrip/mission/trials.hpp"

/// Monte Carlo series of missions (the paper's Section 6.2 trials, and any other scene): what
/// a series is (series.json), its runs on a pool of workers with runs.csv in run order, the
/// merge of a cluster's shards into one series, and the series' outputs. The `trials` command
/// is a front end to this; how one run is made (simulated, or over the link) is the caller's.
namespace planegrip::trials {

/// What a series is, as series.json holds it: enough to resume it, and to tell whether
/// shards are of one series.
struct SeriesSpec {
  std::string scene_file;   ///< absolute, as written
  std::string scene_fnv1a;  ///< the scene file's bytes when the series began (FNV-1a 64, hex)
  int runs = 0;
  long long seed = 1;
  std::string shard = "0/1";  ///< "i/n": the runs with index % n == i
  std::string robot_file;     ///< empty: the scene's robot.description, else the default URDF
  bool over_link = false;     ///< each mission through the protocol, over a pty pair
  std::string link_faults;    ///< "corrupt=R,drop=R,latency_ms=T"
  double slip_scale = 1.0;    ///< every slip sigma of the scene times this
  bool pose_correction = true;
  bool pregrip_view = true;
};

struct Shard {
  int index = 0, count = 1;
};
/// "i/n" with 0 <= i < n <= 100000, digits only, nothing after; InputError otherwise.
Shard ParseShard(const std::string& text);

/// The file's bytes as FNV-1a 64 in hex: the shards of a series and a resumed series must
/// run the same scene, not only one of the same name.
std::string SceneFingerprint(const std::string& scene_file);

/// `dir`/series.json, the scene's fingerprint taken now and its path made absolute.
void WriteSeriesJson(const std::string& dir, SeriesSpec spec);
/// InputError naming the file when it is missing, too large or not a series' (a series
/// begun before slip_scale, pose_correction or pregrip_view existed has their defaults).
SeriesSpec ReadSeriesJson(const std::string& dir);

/// What a pool of runs ended with.
struct PoolResult {
  size_t ended = 0;              ///< runs that ended (kept or not)
  size_t kept = 0;               ///< records handed to `keep`, in the order of `runs`
  std::string failure;           ///< the first failure; empty when none
  bool failure_is_input = true;  ///< `keep` refused (a full disk: InputError), else a run threw
};
using RunOne = std::function<mission::TrialRecord(int run)>;
/// Takes each record in the order of `runs`; may throw InputError (runs.csv unwritable).
using Keep = std::function<void(const mission::TrialRecord&)>;
using Progress = std::function<void(size_t ended, size_t total)>;

/// Runs `runs` on `jobs` workers (1: on this thread), each worker taking the next run in
/// order. A run that ends before those ahead of it waits for them, so `keep` sees the records
/// in the order of `runs` whatever the number of jobs: runs.csv is the same file for any
/// --jobs. Once `stop` is set, or a run or `keep` has failed, no run starts; those under way
/// end (and are kept, in order, when they can be). `progress` is called, under the pool's
/// lock, after each run ends.
PoolResult RunPool(const std::vector<int>& runs, size_t jobs, const RunOne& run_one,
                   const Keep& keep, const std::atomic<bool>& stop, const Progress& progress = {});

/// The shards' runs as one series, after checking that they are one: the same scene (by its
/// bytes), robot, seed, number of runs, link and mission settings; each shard i/n once and
/// all n present; each complete; every row one of its shard's runs, once, with its seed.
/// InputError naming the directory or file and the first difference.
struct MergedSeries {
  SeriesSpec spec;  ///< the first shard's
  std::vector<mission::TrialRecord> records;
};
MergedSeries MergeShards(const std::vector<std::string>& dirs);

/// Writes a series' outputs into `dir`: runs.csv (sorted by run), summary.json (with
/// `interrupted` and the series' mission settings) and the paper's Figs. 13 and 14 (plane
/// centre errors per face and view; the robot's position errors at P, Q and R) as PNG and
/// SVG. Returns the summary.
mission::TrialSummary WriteSeriesOutputs(const std::string& dir,
                                         std::vector<mission::TrialRecord> records,
                                         const SeriesSpec& spec, bool interrupted);

}  // namespace planegrip::trials
