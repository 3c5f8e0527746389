#include "planegrip/io/trial_io.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

constexpr const char* kHeaderStart =
    "run,seed,terminal_state,success,false_carry,reached_grip_pose,width_error_mm,"
    "height_error_mm,observation_p_error_mm,observation_q_error_mm,grip_position_error_mm,"
    "lift_clearance_mm,squeeze_force_n,compute_ms";
constexpr size_t kFields = 14 + 9;

// The header: the fixed columns, then centre_error_mm_<face>_<view> for the nine pairs.
std::string Header() {
  std::string header = kHeaderStart;
  for (const char* face : mission::kTrialFaces) {
    for (const char* view : mission::kTrialViews) {
      header += std::string(",centre_error_mm_") + face + "_" + view;
    }
  }
  return header;
}

nlohmann::json Json(const mission::MeanStd& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"count", s.count}};
}

}  // namespace

std::string RunsCsvRow(const mission::TrialRecord& r) {
  std::ostringstream out;
  out.precision(10);
  out << r.run << ',' << r.seed << ',' << r.terminal_state << ',' << r.success << ','
      << r.false_carry << ',' << r.reached_grip_pose << ',' << r.width_error_mm << ','
      << r.height_error_mm << ',' << r.observation_p_error_mm << ',' << r.observation_q_error_mm
      << ',' << r.grip_position_error_mm << ',' << r.lift_clearance_mm << ',' << r.squeeze_force_n
      << ',' << r.compute_ms;
  for (const auto& row : r.plane_centre_error_mm) {
    for (double e : row) {
      out << ',';
      if (std::isfinite(e)) out << e;  // empty: the face was not detected in that view
    }
  }
  out << "\n";
  return out.str();
}

void WriteRunsCsv(const std::string& path, const std::vector<mission::TrialRecord>& records) {
  std::string text = Header() + "\n";
  for (const auto& r : records) text += RunsCsvRow(r);
  WriteFileBytes(path, text.data(), text.size());
}

void AppendRunsCsv(const std::string& path, const mission::TrialRecord& record) {
  const std::string row = RunsCsvRow(record);
  std::FILE* file = std::fopen(path.c_str(), "a");
  if (file == nullptr) throw InputError(path + ": cannot append (" + std::strerror(errno) + ")");
  const bool ok = std::fwrite(row.data(), 1, row.size(), file) == row.size() &&
                  std::fflush(file) == 0 && fsync(fileno(file)) == 0;
  std::fclose(file);
  if (!ok) throw InputError(path + ": write error");
}

std::vector<mission::TrialRecord> ReadRunsCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line != Header()) {
    throw InputError(path + ": not a runs.csv of planegrip trials (header differs)");
  }
  std::vector<mission::TrialRecord> records;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string item; std::getline(fields, item, ',');) f.push_back(item);
    if (!line.empty() && line.back() == ',') f.push_back("");  // getline drops a last empty field
    if (f.size() != kFields) {
      throw InputError(path + ": line " + std::to_string(number) + " has " +
                       std::to_string(f.size()) + " fields, not " + std::to_string(kFields));
    }
    try {
      mission::TrialRecord r;
      r.run = std::stoi(f[0]);
      r.seed = static_cast<unsigned>(std::stoul(f[1]));
      r.terminal_state = f[2];
      r.success = f[3] == "1";
      r.false_carry = f[4] == "1";
      r.reached_grip_pose = f[5] == "1";
      r.width_error_mm = std::stod(f[6]);
      r.height_error_mm = std::stod(f[7]);
      r.observation_p_error_mm = std::stod(f[8]);
      r.observation_q_error_mm = std::stod(f[9]);
      r.grip_position_error_mm = std::stod(f[10]);
      r.lift_clearance_mm = std::stod(f[11]);
      r.squeeze_force_n = std::stod(f[12]);
      r.compute_ms = std::stod(f[13]);
      for (size_t k = 0; k < 9; ++k) {
        const std::string& e = f[14 + k];
        r.plane_centre_error_mm[k / 3][k % 3] = e.empty() ? std::nan("") : std::stod(e);
      }
      records.push_back(r);
    } catch (const std::exception&) {
      throw InputError(path + ": line " + std::to_string(number) +
                       " has a field that is not a number");
    }
  }
  return records;
}

nlohmann::json TrialSummaryToJson(const mission::TrialSummary& s) {
  nlohmann::json states = nlohmann::json::object();
  for (const auto& [state, count] : s.terminal_states) states[state] = count;
  nlohmann::json centres = nlohmann::json::object();
  for (size_t f = 0; f < 3; ++f) {
    for (size_t v = 0; v < 3; ++v) {
      centres[mission::kTrialFaces[f]][mission::kTrialViews[v]] =
          Json(s.plane_centre_error_mm[f][v]);
    }
  }
  return {{"runs", s.runs},
          {"successes", s.successes},
          {"success_rate", s.runs > 0 ? static_cast<double>(s.successes) / s.runs : 0.0},
          {"false_carries", s.false_carries},
          {"reached_grip_pose", s.reached_grip_pose},
          {"terminal_states", states},
          {"width_error_mm", Json(s.width_error_mm)},
          {"height_error_mm", Json(s.height_error_mm)},
          {"observation_error_mm",
           {{"P", Json(s.observation_p_error_mm)}, {"Q", Json(s.observation_q_error_mm)}}},
          {"plane_centre_error_mm", centres},
          {"grip_position_error_mm", Json(s.grip_position_error_mm)},
          {"lift_clearance_mm", Json(s.lift_clearance_mm)},
          {"squeeze_force_n", Json(s.squeeze_force_n)},
          {"compute_ms", Json(s.compute_ms)}};
}

}  // namespace planegrip::io
