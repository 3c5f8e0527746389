// The mission over the serial link, end to end: `planegrip emulator` on a pseudo-terminal in
// one process, `planegrip mission --link` in another, in real time (about 40 s a mission).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "support/http_client.hpp"
#include "support/temp_dir.hpp"

namespace planegrip {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool WaitFor(const std::string& path, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// The emulator in the background, stopped (SIGTERM) when the test is done with it.
class Emulator {
 public:
  Emulator(const testing::TempDir& dir, const std::string& options) : dir_(dir) {
    const std::string command = std::string(PLANEGRIP_BINARY) + " emulator --scene " +
                                PLANEGRIP_SOURCE_DIR "/config/scenes/paper_box.yaml --pty " +
                                Pty() + " " + options + " > " + dir.File("emulator.log") +
                                " 2>&1 & echo $! > " + dir.File("emulator.pid");
    EXPECT_EQ(std::system(command.c_str()), 0);
    EXPECT_TRUE(WaitFor(Pty() + ".camera", 20.0)) << Read(dir.File("emulator.log"));
    pid_ = std::stoi(Read(dir.File("emulator.pid")));
  }
  ~Emulator() { Stop(); }
  std::string Pty() const { return dir_.File("robot"); }
  nlohmann::json Stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      pid_ = -1;
      WaitFor(Pty() + ".truth.json", 20.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    std::ifstream in(Pty() + ".truth.json");
    return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  }

 private:
  const testing::TempDir& dir_;
  int pid_ = -1;
};

int RunMissionOverLink(const testing::TempDir& dir, const std::string& pty) {
  const std::string command = std::string(PLANEGRIP_BINARY) + " mission --link " + pty + " --out " +
                              dir.File("out") + " > " + dir.File("mission.log") + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(MissionOverTheLink, CarriesThePaperBoxThroughTheProtocol) {
  testing::TempDir dir;
  Emulator emulator(dir, "--seed 3");
  EXPECT_EQ(RunMissionOverLink(dir, emulator.Pty()), 0) << Read(dir.File("mission.log"));
  const nlohmann::json truth = emulator.Stop();
  std::ifstream in(dir.File("out/report.json"));
  ASSERT_TRUE(in) << Read(dir.File("mission.log"));
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["terminal_state"], "carried") << report["message"];
  EXPECT_EQ(report.count("object_truth"), 0u);  // the host knows no scene
  EXPECT_GT(report["link"]["telemetry_received"].get<int>(), 1000);
  EXPECT_EQ(report["link"]["frames_dropped_by_host"].get<int>(), 0);
  // What really happened agrees: held over the carry, and the watchdog never tripped.
  ASSERT_TRUE(truth.is_object()) << Read(dir.File("emulator.log"));
  EXPECT_TRUE(truth["physics"]["carried"].get<bool>()) << truth["physics"]["failure"];
  EXPECT_TRUE(truth["watchdog_trips"].empty());
  EXPECT_EQ(truth["view_poses_true"].size(), 4u);  // O, P, Q and the pre-grip view G1
}

TEST(MissionOverTheLink, ALinkCutDuringTheCarryStopsTheRobotAndEndsInLinkLost) {
  testing::TempDir dir;
  Emulator emulator(dir, "--seed 3 --cut-in-carry-s 1.0");
  EXPECT_EQ(RunMissionOverLink(dir, emulator.Pty()), 1) << Read(dir.File("mission.log"));
  const nlohmann::json truth = emulator.Stop();
  std::ifstream in(dir.File("out/report.json"));
  ASSERT_TRUE(in) << Read(dir.File("mission.log"));
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["terminal_state"], "link_lost") << report["message"];
  EXPECT_NE(report["message"].get<std::string>().find("no telemetry"), std::string::npos)
      << report["message"];
  // The controller's watchdog stopped the robot within 250 ms of the last valid frame.
  ASSERT_TRUE(truth.is_object()) << Read(dir.File("emulator.log"));
  ASSERT_EQ(truth["watchdog_trips"].size(), 1u) << truth.dump();
  const double after = truth["watchdog_trips"][0]["after_last_frame_ms"].get<double>();
  std::printf("watchdog: stopped %.0f ms after the last valid frame\n", after);
  EXPECT_GT(after, 200.0);
  EXPECT_LE(after, 250.0);
  // Stopped short of the full carry.
  EXPECT_LT(truth["physics"]["carried_m"].get<double>(), 0.9);
}

// The console driving the robot over the link: the same page and API, the emulator's robot
// behind the protocol.
TEST(ConsoleOverTheLink, CarriesThePaperBox) {
  testing::TempDir dir;
  Emulator emulator(dir, "");
  testing::Server server(dir, "", "--link " + emulator.Pty());
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  const nlohmann::json idle = testing::Json(testing::Request(server.port, "GET", "/api/state", t));
  EXPECT_TRUE(idle["over_link"].get<bool>());
  const testing::Http preview = testing::Request(server.port, "GET", "/api/preview.png", t);
  EXPECT_EQ(preview.status, 200) << preview.body;
  EXPECT_EQ(idle["robot"]["link_connected"], false);
  ASSERT_EQ(testing::Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  // While the mission holds the link, the panel reads it live: fresh telemetry, armed.
  nlohmann::json live;
  for (int i = 0; i < 100; ++i) {
    live = testing::Json(testing::Request(server.port, "GET", "/api/state", t))["robot"];
    if (live.value("link_connected", false)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(live.value("link_connected", false)) << live.dump();
  EXPECT_LT(live["link"]["telemetry_age_ms"].get<double>(), 500.0);
  EXPECT_GT(live["link"]["telemetry_received"].get<int>(), 0);
  EXPECT_TRUE(live["link"]["armed"].get<bool>());
  EXPECT_EQ(live["arms"]["names"].size(), 8u);
  const nlohmann::json end = server.WaitForEnd(180);
  ASSERT_TRUE(end.is_object()) << server.Log();
  EXPECT_EQ(end["result"]["state"], "carried") << end["result"]["message"];
  EXPECT_EQ(end["robot"]["link_connected"], false);  // the last snapshot, kept
  EXPECT_GT(end["robot"]["link"]["telemetry_received"].get<int>(), 1000);
  const testing::Http report = testing::Request(server.port, "GET", "/api/files/report.json", t);
  EXPECT_EQ(testing::Json(report)["terminal_state"], "carried");
  EXPECT_EQ(testing::Json(report).count("object_truth"), 0u);  // the host knows no scene
  const nlohmann::json truth = emulator.Stop();
  ASSERT_TRUE(truth.is_object()) << Read(dir.File("emulator.log"));
  EXPECT_TRUE(truth["physics"]["carried"].get<bool>()) << truth["physics"]["failure"];
}

// The operator's emergency stop reaches the controller as the protocol's STOP, the mission
// ends robot_stopped, and nothing starts before a reset.
TEST(ConsoleOverTheLink, ItsEmergencyStopReachesTheController) {
  testing::TempDir dir;
  Emulator emulator(dir, "");
  testing::Server server(dir, "", "--link " + emulator.Pty());
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  ASSERT_EQ(testing::Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  ASSERT_TRUE(server.WaitForEvents(1, 60)) << server.Log();  // O seen: on the way to P
  EXPECT_EQ(testing::Request(server.port, "POST", "/api/estop", t, "{}").status, 200);
  const nlohmann::json end = server.WaitForEnd(60);
  ASSERT_TRUE(end.is_object()) << server.Log();
  EXPECT_EQ(end["result"]["state"], "robot_stopped") << end["result"]["message"];
  EXPECT_EQ(end["status"], "stopped");
  EXPECT_EQ(testing::Request(server.port, "POST", "/api/start", t, "{}").status, 409);
  const nlohmann::json truth = emulator.Stop();
  ASSERT_TRUE(truth.is_object()) << Read(dir.File("emulator.log"));
  EXPECT_TRUE(truth["emergency_stopped"].get<bool>()) << truth.dump();
  EXPECT_FALSE(truth["physics"]["carried"].get<bool>());
}

// Over the link the drive commands move the real robot; between two missions they move it
// at most --drive-limit in all (3 m unless told; 0.25 m here), and the one beyond is refused
// before anything is sent.
TEST(ConsoleOverTheLink, DrivingIsBoundedBetweenMissions) {
  testing::TempDir dir;
  Emulator emulator(dir, "");
  testing::Server server(dir, "--drive-limit 0.25", "--link " + emulator.Pty());
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  for (const char* step : {"0.1", "-0.1"}) {
    const testing::Http r = testing::Request(server.port, "POST", "/api/drive", t,
                                             std::string("{\"forward_m\": ") + step + "}");
    ASSERT_EQ(r.status, 200) << step << ": " << r.body;
  }
  const testing::Http beyond =
      testing::Request(server.port, "POST", "/api/drive", t, R"({"forward_m": 0.1})");
  EXPECT_EQ(beyond.status, 409);
  EXPECT_NE(
      beyond.body.find("at most 0.25 m in all between missions over the link (0.20 m driven)"),
      std::string::npos)
      << beyond.body;
  // Turning in place is not travel.
  EXPECT_EQ(testing::Request(server.port, "POST", "/api/drive", t, R"({"turn_deg": 5})").status,
            200);
}

}  // namespace
}  // namespace planegrip
