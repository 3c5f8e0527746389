#include "planegrip/io/trial_io.hpp"

#include <fcntl.h>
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
    "lift_clearance_mm,squeeze_force_n,compute_ms,friction_margin_deg";
constexpr const char* kHeaderEnd = ",measured_mass_kg,lift_rise_mm,squeeze_line_offset_mm";
constexpr size_t kFields = 15 + 9 + 3;

// The header: the fixed columns, then centre_error_mm_<face>_<view> for the nine pairs.
std::string Header() {
  std::string header = kHeaderStart;
  for (const char* face : mission::kTrialFaces) {
    for (const char* view : mission::kTrialViews) {
      header += std::string(",centre_error_mm_") + face + "_" + view;
    }
  }
  return header + kHeaderEnd;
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
      << ',' << r.compute_ms << ',';
  if (std::isfinite(r.friction_margin_deg)) out << r.friction_margin_deg;  // empty: no grip plan
  for (const auto& row : r.plane_centre_error_mm) {
    for (double e : row) {
      out << ',';
      if (std::isfinite(e)) out << e;  // empty: the face was not detected in that view
    }
  }
  for (double v : {r.measured_mass_kg, r.lift_rise_mm, r.squeeze_line_offset_mm}) {
    out << ',';
    if (std::isfinite(v)) out << v;  // empty: no lift, or no grip plan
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
  // One write(2) of the whole row with O_APPEND, then fsync: a row is on disk whole, or (a
  // full disk part-way) torn without its newline, which DropTornLastRow recognises.
  const int fd = open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot append (" + std::strerror(errno) + ")");
  const ssize_t n = write(fd, row.data(), row.size());
  const int write_error = n < 0 ? errno : 0;
  const bool ok = n == static_cast<ssize_t>(row.size()) && fsync(fd) == 0;
  const int error = write_error != 0 ? write_error : errno;
  close(fd);
  if (!ok) {
    throw InputError(path + ": write error (" +
                     (n >= 0 && n < static_cast<ssize_t>(row.size())
                          ? std::string("only ") + std::to_string(n) + " of " +
                                std::to_string(row.size()) + " bytes written"
                          : std::string(std::strerror(error))) +
                     ")");
  }
}

bool DropTornLastRow(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path, 256u << 20);
  if (bytes.empty() || bytes.back() == '\n') return false;
  size_t keep = bytes.size();
  while (keep > 0 && bytes[keep - 1] != '\n') --keep;
  if (truncate(path.c_str(), static_cast<off_t>(keep)) != 0) {
    throw InputError(path + ": cannot drop its torn last row (" + std::strerror(errno) + ")");
  }
  return true;
}

namespace {

// A whole field as a number, or false: no sign where none belongs, no trailing text.
bool ParseInt(const std::string& text, long long lo, long long hi, long long* value) {
  if (text.empty() || text.size() > 19) return false;
  size_t used = 0;
  try {
    *value = std::stoll(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size() && *value >= lo && *value <= hi;
}

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  size_t used = 0;
  try {
    *value = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size();
}

}  // namespace

std::vector<mission::TrialRecord> ReadRunsCsv(const std::string& path) {
  // A million runs of about 200 bytes: 256 MiB is room enough, and a bound.
  const std::vector<uint8_t> bytes = ReadFileBytes(path, 256u << 20);
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::string line;
  if (!std::getline(in, line) || line != Header()) {
    throw InputError(path + ": not a runs.csv of planegrip trials (header differs)");
  }
  std::vector<std::string> names;  // the columns, for the messages
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::vector<mission::TrialRecord> records;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string item; std::getline(fields, item, ',');) f.push_back(item);
    if (!line.empty() && line.back() == ',') f.push_back("");  // getline drops a last empty field
    const std::string where = path + ": line " + std::to_string(number);
    if (f.size() != kFields) {
      throw InputError(where + " has " + std::to_string(f.size()) + " fields, not " +
                       std::to_string(kFields));
    }
    const auto bad = [&](size_t k, const std::string& what) {
      return InputError(where + ": " + names[k] + " '" + f[k].substr(0, 40) + "' " + what);
    };
    mission::TrialRecord r;
    long long integer = 0;
    if (!ParseInt(f[0], 0, 999999999, &integer)) throw bad(0, "is not a run number >= 0");
    r.run = static_cast<int>(integer);
    if (!ParseInt(f[1], 0, 4294967295LL, &integer)) throw bad(1, "is not a seed (0 to 2^32 - 1)");
    r.seed = static_cast<unsigned>(integer);
    mission::MissionState state;
    if (!mission::MissionStateFromString(f[2], &state)) throw bad(2, "is not a mission state");
    r.terminal_state = f[2];
    bool* const flags[3] = {&r.success, &r.false_carry, &r.reached_grip_pose};
    for (size_t k = 3; k < 6; ++k) {
      if (f[k] != "0" && f[k] != "1") throw bad(k, "must be 0 or 1");
      *flags[k - 3] = f[k] == "1";
    }
    // A carried state is a success or a false carry (the judge saw no carry), never both;
    // any other state is neither.
    const bool carried = state == mission::MissionState::kCarried;
    if (r.success && !carried) throw bad(3, "disagrees with the terminal state " + f[2]);
    if (r.false_carry && (!carried || r.success)) {
      throw bad(4, "disagrees with the terminal state and success");
    }
    if (carried && !r.success && !r.false_carry) {
      throw bad(3, "is 0, but a carried run is a success or a false carry");
    }
    double* const numbers[8] = {&r.width_error_mm,         &r.height_error_mm,
                                &r.observation_p_error_mm, &r.observation_q_error_mm,
                                &r.grip_position_error_mm, &r.lift_clearance_mm,
                                &r.squeeze_force_n,        &r.compute_ms};
    for (size_t k = 6; k < 14; ++k) {
      if (!ParseNumber(f[k], numbers[k - 6])) throw bad(k, "is not a number");
    }
    r.friction_margin_deg = std::nan("");
    if (!f[14].empty() && !ParseNumber(f[14], &r.friction_margin_deg)) {
      throw bad(14, "is not a number or empty");
    }
    for (size_t k = 0; k < 9; ++k) {
      const std::string& e = f[15 + k];
      double& centre = r.plane_centre_error_mm[k / 3][k % 3];
      centre = std::nan("");
      if (!e.empty() && !ParseNumber(e, &centre)) throw bad(15 + k, "is not a number or empty");
    }
    double* const optional[3] = {&r.measured_mass_kg, &r.lift_rise_mm, &r.squeeze_line_offset_mm};
    for (size_t k = 0; k < 3; ++k) {
      const std::string& e = f[24 + k];
      *optional[k] = std::nan("");
      if (!e.empty() && !ParseNumber(e, optional[k])) throw bad(24 + k, "is not a number or empty");
    }
    records.push_back(r);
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
          {"compute_ms", Json(s.compute_ms)},
          {"friction_margin_deg", Json(s.friction_margin_deg)}};
}

}  // namespace planegrip::io
