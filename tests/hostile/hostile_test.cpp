// The hostile-input suite: tests/hostile/make_cases.sh writes several hundred bad inputs
// across every command (bad files of every kind, bad values in every file, bad arguments,
// outputs that cannot be written, plans that cannot be made); each is run here as a user
// would run it. Each must exit with the case's code (2: bad input, 1: a status) and name what
// the case names (the file, key or option); none may crash, run over 20 s or use over 2 GB.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/temp_dir.hpp"

namespace planegrip {
namespace {

struct Case {
  std::string kind, text, arguments;
  int exit_code = 0;
};

struct Result {
  bool exited = false, timed_out = false;
  int code = -1, signal = 0;
  long max_rss_kb = 0;
  double seconds = 0.0;
  std::string output;
};

constexpr double kTimeLimitS = 20.0;
constexpr long kMemoryLimitKb = 2L * 1024 * 1024;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs `planegrip ARGUMENTS` by /bin/sh in `dir` (exec: the shell becomes the program, so its
// resources are the program's), output to a file; killed at the time limit.
Result RunCase(const std::string& dir, const std::string& arguments) {
  const std::string log = dir + "/case.log";
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (chdir(dir.c_str()) != 0) _exit(127);
    const std::string command = "exec " PLANEGRIP_BINARY " " + arguments + " >case.log 2>&1";
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  Result r;
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t done = wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r.seconds > kTimeLimitS) {
      r.timed_out = true;
      kill(-pid, SIGKILL);
      wait4(pid, &status, 0, &usage);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.exited = WIFEXITED(status);
  r.code = r.exited ? WEXITSTATUS(status) : -1;
  r.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  r.max_rss_kb = usage.ru_maxrss;
  r.output = Slurp(log);
  return r;
}

TEST(HostileInput, EveryCaseIsAnsweredCleanly) {
  testing::TempDir dir;
  const std::string out = dir.path().string();
  const std::string generate = "bash " PLANEGRIP_SOURCE_DIR
                               "/tests/hostile/make_cases.sh " PLANEGRIP_SOURCE_DIR " " +
                               out + " " PLANEGRIP_BINARY " 2>" + out + "/make_cases.log";
  ASSERT_EQ(std::system(generate.c_str()), 0) << Slurp(out + "/make_cases.log");
  std::vector<Case> cases;
  std::ifstream in(out + "/cases.tsv");
  for (std::string line; std::getline(in, line);) {
    std::stringstream fields(line);
    Case c;
    std::string code;
    std::getline(fields, c.kind, '\t');
    std::getline(fields, code, '\t');
    std::getline(fields, c.text, '\t');
    std::getline(fields, c.arguments);
    c.exit_code = std::stoi(code);
    cases.push_back(c);
  }
  ASSERT_GE(cases.size(), 300u);
  std::map<std::string, std::pair<int, int>> by_kind;  // passed, run
  double slowest = 0.0;
  long largest = 0;
  int failures = 0;
  for (const Case& c : cases) {
    const Result r = RunCase(out, c.arguments);
    slowest = std::max(slowest, r.seconds);
    largest = std::max(largest, r.max_rss_kb);
    std::string why;
    if (r.timed_out) {
      why = "ran over " + std::to_string(kTimeLimitS) + " s";
    } else if (r.signal != 0) {
      why = "killed by signal " + std::to_string(r.signal);
    } else if (r.code != c.exit_code) {
      why = "exit " + std::to_string(r.code) + ", not " + std::to_string(c.exit_code);
    } else if (r.output.find(c.text) == std::string::npos) {
      why = "does not name '" + c.text + "'";
    } else if (r.max_rss_kb > kMemoryLimitKb) {
      why = "used " + std::to_string(r.max_rss_kb / 1024) + " MB";
    } else if (r.output.find("internal error") != std::string::npos) {
      why = "an internal error";
    }
    ++by_kind[c.kind].second;
    if (why.empty()) {
      ++by_kind[c.kind].first;
      continue;
    }
    ++failures;
    ADD_FAILURE() << c.kind << ": planegrip " << c.arguments << "\n  " << why
                  << "\n  printed: " << r.output.substr(0, 400);
  }
  std::printf("hostile input: %zu cases, %d failed; slowest %.2f s, largest %ld MB\n", cases.size(),
              failures, slowest, largest / 1024);
  for (const auto& [kind, counts] : by_kind) {
    std::printf("  %-14s %3d of %3d\n", kind.c_str(), counts.first, counts.second);
  }
}

}  // namespace
}  // namespace planegrip
