#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "planegrip/mission/trials.hpp"

namespace planegrip::io {

/// runs.csv: a header line, then one line per run (the fields of TrialRecord).
void WriteRunsCsv(const std::string& path, const std::vector<mission::TrialRecord>& records);
/// One record as a line of runs.csv, and that line appended to `path` and flushed to disk
/// (InputError naming the file when it cannot be).
std::string RunsCsvRow(const mission::TrialRecord& record);
void AppendRunsCsv(const std::string& path, const mission::TrialRecord& record);
/// A runs.csv whose last row has no newline (a write the disk cut short): that row removed.
/// True when one was.
bool DropTornLastRow(const std::string& path);
/// Reads a runs.csv that WriteRunsCsv wrote. Throws InputError naming the file and line.
std::vector<mission::TrialRecord> ReadRunsCsv(const std::string& path);

/// summary.json: {"runs", "successes", "success_rate", "reached_grip_pose",
/// "width_error_mm": {"mean", "std"}, "height_error_mm", "observation_error_mm": {"P", "Q"},
/// "grip_position_error_mm", "compute_ms"}.
nlohmann::json TrialSummaryToJson(const mission::TrialSummary& summary);

}  // namespace planegrip::io
