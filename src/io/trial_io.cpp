#include "planegrip/io/trial_io.hpp"

#include <fstream>
#include <sstream>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

constexpr const char* kHeader =
    "run,seed,terminal_state,success,reached_grip_pose,width_error_mm,height_error_mm,"
    "observation_p_error_mm,observation_q_error_mm,grip_position_error_mm,compute_ms";

nlohmann::json Json(const mission::MeanStd& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"count", s.count}};
}

}  // namespace

void WriteRunsCsv(const std::string& path, const std::vector<mission::TrialRecord>& records) {
  std::ostringstream out;
  out.precision(10);
  out << kHeader << "\n";
  for (const auto& r : records) {
    out << r.run << ',' << r.seed << ',' << r.terminal_state << ',' << r.success << ','
        << r.reached_grip_pose << ',' << r.width_error_mm << ',' << r.height_error_mm << ','
        << r.observation_p_error_mm << ',' << r.observation_q_error_mm << ','
        << r.grip_position_error_mm << ',' << r.compute_ms << "\n";
  }
  const std::string text = out.str();
  WriteFileBytes(path, text.data(), text.size());
}

std::vector<mission::TrialRecord> ReadRunsCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line != kHeader) {
    throw InputError(path + ": not a runs.csv of planegrip trials (header differs)");
  }
  std::vector<mission::TrialRecord> records;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string item; std::getline(fields, item, ',');) f.push_back(item);
    if (f.size() != 11) {
      throw InputError(path + ": line " + std::to_string(number) + " has " +
                       std::to_string(f.size()) + " fields, not 11");
    }
    try {
      mission::TrialRecord r;
      r.run = std::stoi(f[0]);
      r.seed = static_cast<unsigned>(std::stoul(f[1]));
      r.terminal_state = f[2];
      r.success = f[3] == "1";
      r.reached_grip_pose = f[4] == "1";
      r.width_error_mm = std::stod(f[5]);
      r.height_error_mm = std::stod(f[6]);
      r.observation_p_error_mm = std::stod(f[7]);
      r.observation_q_error_mm = std::stod(f[8]);
      r.grip_position_error_mm = std::stod(f[9]);
      r.compute_ms = std::stod(f[10]);
      records.push_back(r);
    } catch (const std::exception&) {
      throw InputError(path + ": line " + std::to_string(number) + " has a field that is not a number");
    }
  }
  return records;
}

nlohmann::json TrialSummaryToJson(const mission::TrialSummary& s) {
  return {{"runs", s.runs},
          {"successes", s.successes},
          {"success_rate", s.runs > 0 ? static_cast<double>(s.successes) / s.runs : 0.0},
          {"reached_grip_pose", s.reached_grip_pose},
          {"note", "gripping needs the physics simulation, not built yet: no run succeeds"},
          {"width_error_mm", Json(s.width_error_mm)},
          {"height_error_mm", Json(s.height_error_mm)},
          {"observation_error_mm", {{"P", Json(s.observation_p_error_mm)},
                                    {"Q", Json(s.observation_q_error_mm)}}},
          {"grip_position_error_mm", Json(s.grip_position_error_mm)},
          {"compute_ms", Json(s.compute_ms)}};
}

}  // namespace planegrip::io
