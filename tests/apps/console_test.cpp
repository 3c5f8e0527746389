// planegrip serve's HTTP API from a C++ client: every status code it promises, the mission
// started, watched, aborted and emergency-stopped through it, twenty watchers at once, and a
// thousand malformed requests that must leave it serving.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/http_client.hpp"
#include "support/temp_dir.hpp"

namespace planegrip {
namespace {

using testing::Connect;
using testing::Http;
using testing::Json;
using testing::Raw;
using testing::Request;
using testing::Server;

TEST(Console, EveryRequestNeedsTheToken) {
  testing::TempDir dir;
  Server server(dir);
  ASSERT_GT(server.port, 0) << server.Log();
  EXPECT_NE(server.url.find("?token=" + server.token), std::string::npos) << server.url;
  EXPECT_EQ(Request(server.port, "GET", "/api/state", "").status, 401);
  EXPECT_EQ(Request(server.port, "GET", "/api/state", "wrong-token-0123456789abcd").status, 401);
  EXPECT_EQ(Request(server.port, "GET", "/api/state?token=nope", "").status, 401);
  EXPECT_EQ(Request(server.port, "POST", "/api/start", "", "{}").status, 401);
  EXPECT_EQ(Request(server.port, "POST", "/api/estop", "", "{}").status, 401);
  const Http page = Request(server.port, "GET", "/", "");
  EXPECT_EQ(page.status, 401);
  EXPECT_NE(page.body.find("Access refused"), std::string::npos) << page.body;
  EXPECT_EQ(Request(server.port, "GET", "/api/state?token=" + server.token, "").status, 200);
  const Http state = Request(server.port, "GET", "/api/state", server.token);
  ASSERT_EQ(state.status, 200);
  EXPECT_EQ(Json(state)["status"], "idle");
  EXPECT_EQ(Json(state)["scene"], "paper_box");
}

// The token by its edges: one character short, one long, empty, a prefix; each refused for
// reading and for commands.
TEST(Console, ATokenOneCharacterShortOrLongOrEmptyIsRefused) {
  testing::TempDir dir;
  Server server(dir);
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  for (const std::string& wrong :
       {t.substr(0, t.size() - 1), t + "x", t.substr(0, 1), std::string("Bearer"), t + t}) {
    const std::string headers = "Host: 127.0.0.1\r\nAuthorization: Bearer " + wrong +
                                "\r\nContent-Type: application/json\r\n";
    EXPECT_EQ(testing::WithHeaders(server.port, "GET", "/api/state", headers).status, 401) << wrong;
    EXPECT_EQ(testing::WithHeaders(server.port, "POST", "/api/start", headers, "{}").status, 401)
        << wrong;
    EXPECT_EQ(Request(server.port, "GET", "/api/state?token=" + wrong, "").status, 401) << wrong;
  }
  const std::string empty = "Host: 127.0.0.1\r\nAuthorization: Bearer \r\n";
  EXPECT_EQ(testing::WithHeaders(server.port, "GET", "/api/state", empty).status, 401);
  EXPECT_EQ(Request(server.port, "GET", "/api/state?token=", "").status, 401);
  EXPECT_EQ(Json(Request(server.port, "GET", "/api/state", t))["status"], "idle");
}

// A command's body by its limit: exactly 4096 bytes is read, one more is 413.
TEST(Console, ACommandBodyOfExactlyTheLimitIsTakenAndOneByteMoreIsNot) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string at_limit = "{}" + std::string(4094, ' ');
  ASSERT_EQ(at_limit.size(), 4096u);
  EXPECT_EQ(Request(server.port, "POST", "/api/reset", server.token, at_limit).status, 200);
  EXPECT_EQ(Request(server.port, "POST", "/api/reset", server.token, at_limit + " ").status, 413);
}

// Commands come only from the console's own page (issue 28): the token in the Authorization
// header (a cookie or the URL's token, which a page of another origin can make the browser
// send, are not enough), a JSON body, and no foreign Origin or Sec-Fetch-Site. Nothing such a
// request asks for happens.
TEST(Console, ACommandFromAnotherOriginOrWithoutTheHeaderChangesNothing) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  const std::string own = "127.0.0.1:" + std::to_string(server.port);
  const std::string json = "Content-Type: application/json\r\n";
  const std::string bearer = "Authorization: Bearer " + t + "\r\n";
  struct Case {
    const char* what;
    std::string path, headers;
    int status;
  };
  const std::vector<Case> cases = {
      {"the cookie only", "/api/start",
       "Host: " + own + "\r\nCookie: planegrip_token=" + t + "\r\n" + json, 401},
      {"the URL's token only", "/api/start?token=" + t, "Host: " + own + "\r\n" + json, 401},
      {"a text/plain form post", "/api/estop",
       "Host: " + own + "\r\n" + bearer + "Content-Type: text/plain\r\n", 415},
      {"no content type", "/api/start", "Host: " + own + "\r\n" + bearer, 415},
      {"a page on another port", "/api/start",
       "Host: " + own + "\r\n" + bearer + json + "Origin: http://127.0.0.1:9999\r\n", 403},
      {"a page of another name", "/api/estop",
       "Host: " + own + "\r\n" + bearer + json + "Origin: http://evil.example\r\n", 403},
      {"Sec-Fetch-Site cross-site", "/api/start",
       "Host: " + own + "\r\n" + bearer + json + "Sec-Fetch-Site: cross-site\r\n", 403},
      {"Sec-Fetch-Site same-site", "/api/drive",
       "Host: " + own + "\r\n" + bearer + json + "Sec-Fetch-Site: same-site\r\n", 403},
  };
  for (const Case& k : cases) {
    const Http r = testing::WithHeaders(server.port, "POST", k.path, k.headers,
                                        k.path == "/api/drive" ? R"({"turn_deg": 5})" : "{}");
    EXPECT_EQ(r.status, k.status) << k.what << ": " << r.body;
    const nlohmann::json state = Json(Request(server.port, "GET", "/api/state", t));
    EXPECT_EQ(state["status"], "idle") << k.what;  // not started, not stopped
    EXPECT_EQ(state["runs"], 0) << k.what;
    EXPECT_DOUBLE_EQ(state["start"]["yaw_deg"].get<double>(), 0.0) << k.what;  // not driven
  }
  // The page's own request: its origin, same-origin, the header and JSON.
  const Http own_page =
      testing::WithHeaders(server.port, "POST", "/api/drive",
                           "Host: " + own + "\r\n" + bearer + json + "Origin: http://" + own +
                               "\r\nSec-Fetch-Site: same-origin\r\n",
                           R"({"turn_deg": 5})");
  EXPECT_EQ(own_page.status, 200) << own_page.body;
}

// A Host that is not the console's (a DNS name rebound to 127.0.0.1) is served nothing, the
// page included; a name given with --allow-host is.
TEST(Console, AForeignHostIsServedNothing) {
  testing::TempDir dir;
  Server server(dir, "--allow-host robot-pc.local");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  const std::string port = std::to_string(server.port);
  for (const std::string& host :
       std::vector<std::string>{"evil.example", "evil.example:" + port, "127.0.0.2", "127.0.0.1:1",
                                "robot-pc.local.evil.example"}) {
    const std::string headers = "Host: " + host + "\r\nAuthorization: Bearer " + t + "\r\n";
    for (const char* path : {"/", "/api/state", "/api/preview.png", "/static/console.js"}) {
      const Http r = testing::WithHeaders(server.port, "GET", path, headers);
      EXPECT_EQ(r.status, 421) << host << path;
      EXPECT_EQ(r.body.find("planegrip"), std::string::npos) << host << path;
    }
    EXPECT_EQ(testing::WithHeaders(server.port, "POST", "/api/estop",
                                   headers + "Content-Type: application/json\r\n", "{}")
                  .status,
              421)
        << host;
  }
  const Http no_host =
      Raw(server.port, "GET /api/state HTTP/1.0\r\nAuthorization: Bearer " + t + "\r\n\r\n");
  EXPECT_EQ(no_host.status, 421);
  EXPECT_EQ(Json(Request(server.port, "GET", "/api/state", t))["status"], "idle");
  for (const std::string& host :
       std::vector<std::string>{"localhost:" + port, "ROBOT-PC.local:" + port, "robot-pc.local"}) {
    EXPECT_EQ(testing::WithHeaders(server.port, "GET", "/api/state",
                                   "Host: " + host + "\r\nAuthorization: Bearer " + t + "\r\n")
                  .status,
              200)
        << host;
  }
}

// One operator controls, the others watch: with the lock taken, another page's start,
// drive, abort and reset are refused 423 and change nothing, its E-STOP is taken; the holder
// commands; a take-over needs "force"; the lock lapses when its holder goes quiet.
TEST(Console, TheControlLockLetsOneOperatorCommandAndEveryoneStop) {
  testing::TempDir dir;
  Server server(dir, "--pace 0 --control-lapse 1");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  const auto post = [&](const std::string& path, const std::string& body,
                        const std::string& control = "") {
    std::string headers =
        "Host: 127.0.0.1\r\nAuthorization: Bearer " + t + "\r\nContent-Type: application/json\r\n";
    if (!control.empty()) headers += "X-Planegrip-Control: " + control + "\r\n";
    return testing::WithHeaders(server.port, "POST", path, headers, body);
  };
  const auto state = [&](const std::string& control = "") {
    std::string headers = "Host: 127.0.0.1\r\nAuthorization: Bearer " + t + "\r\n";
    if (!control.empty()) headers += "X-Planegrip-Control: " + control + "\r\n";
    return Json(testing::WithHeaders(server.port, "GET", "/api/state", headers));
  };
  EXPECT_EQ(state()["control"]["held"], false);
  // Nobody holds it: a script alone commands without one.
  EXPECT_EQ(post("/api/drive", R"({"turn_deg": 2})").status, 200);
  const Http taken = post("/api/control", R"({"take": true, "name": "laptop"})");
  ASSERT_EQ(taken.status, 200) << taken.body;
  const std::string id = Json(taken)["control"]["id"];
  ASSERT_EQ(id.size(), 32u);
  const nlohmann::json start = state()["start"];
  for (const char* path : {"/api/start", "/api/abort", "/api/reset"}) {
    const Http r = post(path, "{}");
    EXPECT_EQ(r.status, 423) << path << ": " << r.body;
    EXPECT_NE(r.body.find("laptop"), std::string::npos) << r.body;
  }
  EXPECT_EQ(post("/api/drive", R"({"forward_m": 0.05})").status, 423);
  EXPECT_EQ(post("/api/drive", R"({"forward_m": 0.05})", "0123456789abcdef0123456789abcdef").status,
            423);                      // a guessed id
  EXPECT_EQ(state()["start"], start);  // nothing moved
  EXPECT_EQ(state()["status"], "idle");
  // The watcher sees who controls; the holder sees that it does.
  EXPECT_EQ(state()["control"]["by"], "laptop");
  EXPECT_EQ(state()["control"]["yours"], false);
  EXPECT_EQ(state(id)["control"]["yours"], true);
  // A second take is refused without force, and takes over with it.
  EXPECT_EQ(post("/api/control", R"({"take": true, "name": "phone"})").status, 409);
  EXPECT_EQ(post("/api/control", R"({"take": true, "name": ""})").status, 400);
  EXPECT_EQ(post("/api/control", R"({"take": "yes"})").status, 400);
  // E-STOP is anyone's, and the stop is the holder's to reset.
  EXPECT_EQ(post("/api/estop", "{}").status, 200);
  EXPECT_EQ(post("/api/reset", "{}").status, 423);
  EXPECT_EQ(post("/api/reset", "{}", id).status, 200);
  EXPECT_EQ(post("/api/drive", R"({"forward_m": 0.05})", id).status, 200);
  const Http over = post("/api/control", R"({"take": true, "name": "phone", "force": true})");
  ASSERT_EQ(over.status, 200);
  const std::string phone = Json(over)["control"]["id"];
  EXPECT_EQ(post("/api/drive", R"({"forward_m": 0.05})", id).status, 423);  // the laptop lost it
  EXPECT_EQ(post("/api/control", R"({"release": true})", id).status, 409);
  EXPECT_EQ(post("/api/drive", R"({"forward_m": -0.05})", phone).status, 200);
  EXPECT_EQ(post("/api/control", R"({"release": true})", phone).status, 200);
  EXPECT_EQ(state()["control"]["held"], false);
  // Taken again, then left quiet beyond the lapse (1 s here): gone.
  ASSERT_EQ(post("/api/control", R"({"take": true})").status, 200);
  EXPECT_EQ(post("/api/drive", R"({"turn_deg": 1})").status, 423);
  // Polled: released within a bound after the lapse, not timed to it.
  const auto quiet = std::chrono::steady_clock::now();
  while (state()["control"]["held"] == true &&
         std::chrono::steady_clock::now() - quiet < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_GE(std::chrono::steady_clock::now() - quiet, std::chrono::milliseconds(900));
  EXPECT_EQ(state()["control"]["held"], false);
  EXPECT_EQ(post("/api/drive", R"({"turn_deg": 1})").status, 200);
}

// Driving is bounded by the scene: the robot stays within 3 m of the object.
TEST(Console, DrivingIsBoundedByTheScene) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  ASSERT_EQ(Request(server.port, "POST", "/api/drive", t, R"({"turn_deg": 90})").status, 200);
  ASSERT_EQ(Request(server.port, "POST", "/api/drive", t, R"({"turn_deg": 90})").status, 200);
  int moved = 0;
  Http last;
  for (int i = 0; i < 40; ++i) {  // away from the object, 0.5 m at a time
    last = Request(server.port, "POST", "/api/drive", t, R"({"forward_m": 0.5})");
    if (last.status != 200) break;
    ++moved;
  }
  EXPECT_EQ(last.status, 409);
  EXPECT_NE(last.body.find("3 m from the object"), std::string::npos) << last.body;
  EXPECT_GE(moved, 3);
  EXPECT_LE(moved, 8);
  const nlohmann::json start = Json(Request(server.port, "GET", "/api/state", t))["start"];
  EXPECT_LT(std::hypot(start["x_m"].get<double>(), start["y_m"].get<double>()), 4.0);
}

// An emergency stop is latched whenever it comes: while idle nothing starts until a reset.
TEST(Console, AnEmergencyStopWhileIdleIsLatchedUntilAReset) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  EXPECT_EQ(Request(server.port, "POST", "/api/estop", t, "{}").status, 200);
  EXPECT_EQ(Json(Request(server.port, "GET", "/api/state", t))["status"], "stopped");
  EXPECT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 409);
  EXPECT_EQ(Request(server.port, "POST", "/api/drive", t, R"({"turn_deg": 5})").status, 409);
  EXPECT_EQ(Request(server.port, "POST", "/api/reset", t, "{}").status, 200);
  EXPECT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  const nlohmann::json end = server.WaitForEnd();
  ASSERT_TRUE(end.is_object()) << server.Log();
  EXPECT_EQ(end["status"], "finished");  // the reset cleared the stop: this run was not stopped
}

// The preview renders from the robot, which a running mission is using: refused meanwhile.
TEST(Console, ThePreviewIsRefusedWhileAMissionRuns) {
  testing::TempDir dir;
  Server server(dir, "--pace 1");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  ASSERT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  EXPECT_EQ(Request(server.port, "GET", "/api/preview.png", t).status, 409);
  EXPECT_EQ(Request(server.port, "POST", "/api/abort", t, "{}").status, 202);
  ASSERT_TRUE(server.WaitForEnd().is_object());
  EXPECT_EQ(Request(server.port, "GET", "/api/preview.png", t).status, 200);
}

// A restart with the same --out numbers its runs on from the last one: a new run never
// takes an old run's directory, and serves only its own files.
TEST(Console, ARestartNeverReusesARunDirectory) {
  testing::TempDir dir;
  int first_run = 0;
  {
    Server server(dir, "--pace 0");
    ASSERT_GT(server.port, 0) << server.Log();
    const Http start = Request(server.port, "POST", "/api/start", server.token, "{}");
    ASSERT_EQ(start.status, 202);
    first_run = Json(start)["run"];
    ASSERT_TRUE(server.WaitForEnd().is_object());
  }
  ASSERT_TRUE(std::filesystem::is_directory(dir.File("out/run-" + std::to_string(first_run))));
  // A marker in the old run: the new run must not serve it.
  std::ofstream(dir.File("out/run-" + std::to_string(first_run) + "/old.json")) << "{}";
  Server again(dir, "--pace 1");
  ASSERT_GT(again.port, 0) << again.Log();
  EXPECT_EQ(Json(Request(again.port, "GET", "/api/state", again.token))["runs"], first_run);
  const Http start = Request(again.port, "POST", "/api/start", again.token, "{}");
  ASSERT_EQ(start.status, 202);
  EXPECT_EQ(Json(start)["run"], first_run + 1);
  EXPECT_EQ(Request(again.port, "POST", "/api/abort", again.token, "{}").status, 202);
  ASSERT_TRUE(again.WaitForEnd().is_object());
  EXPECT_EQ(Request(again.port, "GET", "/api/files/old.json", again.token).status, 404);
  EXPECT_EQ(Request(again.port, "GET", "/api/files/report.json", again.token).status, 200);
}

TEST(Console, AnswersEveryBadRequestWithItsStatus) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  const int port = server.port;
  EXPECT_EQ(Request(port, "GET", "/api/nothing", t).status, 404);
  EXPECT_EQ(Request(port, "POST", "/api/nothing", t, "{}").status, 404);
  EXPECT_EQ(Request(port, "POST", "/elsewhere", t, "{}").status, 404);
  EXPECT_EQ(Request(port, "PUT", "/api/start", t, "{}").status, 405);
  EXPECT_EQ(Request(port, "DELETE", "/api/state", t).status, 405);
  EXPECT_EQ(Request(port, "POST", "/api/start", t, "{not json").status, 400);
  EXPECT_EQ(Request(port, "POST", "/api/start", t, "[1, 2]").status, 400);
  EXPECT_EQ(Request(port, "POST", "/api/start", t, R"({"seed": -1})").status, 400);
  EXPECT_EQ(Request(port, "POST", "/api/drive", t, R"({"forward_m": 7})").status, 400);
  EXPECT_EQ(Request(port, "POST", "/api/drive", t, R"({"turn_deg": "left"})").status, 400);
  EXPECT_EQ(Request(port, "POST", "/api/drive", t, R"({"forward_m": 0.1, "turn_deg": 5})").status,
            400);
  EXPECT_EQ(Request(port, "POST", "/api/start", t, std::string(5000, ' ')).status, 413);
  EXPECT_EQ(Request(port, "POST", "/api/abort", t, "{}").status, 409);  // nothing runs
  // Static files by name only: nothing outside the page's folder.
  EXPECT_EQ(Request(port, "GET", "/static/console.js", t).status, 200);
  for (const char* path :
       {"/static/../../../../etc/passwd", "/static/%2e%2e/%2e%2e/etc/passwd",
        "/static/..%2f..%2fetc%2fpasswd", "/static/.hidden.js", "/static/console.js/..",
        "/api/files/../../token", "/api/files/%2e%2e%2ftoken", "/api/views/../1.png"}) {
    const Http r = Request(port, "GET", path, t);
    EXPECT_TRUE(r.status == 404 || r.status == 400) << path << ": " << r.status;
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << path;
    EXPECT_EQ(r.body.find("test-token"), std::string::npos) << path;
  }
  // Headers beyond the server's limit are refused, and it goes on serving.
  const Http huge = Raw(port, "GET /api/state HTTP/1.1\r\nX-Big: " + std::string(20000, 'a') +
                                  "\r\nAuthorization: Bearer " + t + "\r\n\r\n");
  EXPECT_NE(huge.status, 200);
  EXPECT_EQ(Request(port, "GET", "/api/state", t).status, 200);
}

TEST(Console, CarriesThePaperBoxAndOffersItsOutputs) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  EXPECT_EQ(Request(server.port, "POST", "/api/drive", t, R"({"turn_deg": 2})").status, 200);
  EXPECT_EQ(Request(server.port, "POST", "/api/drive", t, R"({"turn_deg": -2})").status, 200);
  const Http preview = Request(server.port, "GET", "/api/preview.png", t);
  ASSERT_EQ(preview.status, 200);
  EXPECT_EQ(preview.body.substr(1, 3), "PNG");
  const Http start = Request(server.port, "POST", "/api/start", t, R"({"seed": 3})");
  EXPECT_EQ(start.status, 202) << start.body;
  const nlohmann::json end = server.WaitForEnd();
  ASSERT_TRUE(end.is_object()) << server.Log();
  EXPECT_EQ(end["status"], "finished");
  EXPECT_EQ(end["result"]["state"], "carried") << end["result"]["message"];
  EXPECT_NEAR(end["result"]["estimate"]["width_m"].get<double>(), 0.270, 0.020);
  EXPECT_FALSE(end["result"]["grip_pose"].is_null());
  // The carry drawn: from R, the motion's carry (1 m) ahead.
  ASSERT_FALSE(end["result"]["carry_end"].is_null());
  EXPECT_NEAR(end["result"]["carry_end"]["x_m"].get<double>() -
                  end["result"]["grip_pose"]["x_m"].get<double>(),
              1.0, 0.05);
  // The robot panel: the last snapshot, the arms' eight joints (a carry's efforts in them).
  const nlohmann::json& robot = end["robot"];
  ASSERT_TRUE(robot.contains("arms")) << robot.dump();
  ASSERT_EQ(robot["arms"]["names"].size(), 8u);
  EXPECT_EQ(robot["arms"]["names"][2], "left elbow");
  EXPECT_EQ(robot["arms"]["position_deg"].size(), 8u);
  EXPECT_EQ(robot["arms"]["effort_nm"].size(), 8u);
  EXPECT_TRUE(robot.contains("pose") && robot.contains("truth"));
  EXPECT_GE(robot["age_s"].get<double>(), 0.0);
  EXPECT_FALSE(robot.contains("link"));  // the simulator has none
  const Http report = Request(server.port, "GET", "/api/files/report.json", t);
  ASSERT_EQ(report.status, 200);
  EXPECT_EQ(Json(report)["terminal_state"], "carried");
  EXPECT_EQ(Json(report)["views"].size(), 4u);  // O, P, Q and the pre-grip view G1
  for (int k = 0; k < 4; ++k) {
    const Http view = Request(server.port, "GET", "/api/views/" + std::to_string(k) + ".png", t);
    EXPECT_EQ(view.status, 200);
    EXPECT_EQ(view.body.substr(1, 3), "PNG");
  }
  EXPECT_EQ(Request(server.port, "GET", "/api/views/4.png", t).status, 404);
  EXPECT_EQ(Request(server.port, "GET", "/api/files/run.png", t).status, 200);
  EXPECT_EQ(Request(server.port, "GET", "/api/files/nothing.json", t).status, 404);
}

TEST(Console, AbortEndsTheMissionWithTheArmsStowedAndAStopNeedsAReset) {
  testing::TempDir dir;
  Server server(dir, "--pace 1");  // as fast as the robot: the mission runs long enough
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  ASSERT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  EXPECT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 409);
  EXPECT_EQ(Request(server.port, "POST", "/api/drive", t, R"({"forward_m": 0.1})").status, 409);
  EXPECT_EQ(Request(server.port, "POST", "/api/reset", t, "{}").status, 409);
  ASSERT_TRUE(server.WaitForEvents(1)) << server.Log();  // O seen: on its way to P
  EXPECT_EQ(Request(server.port, "POST", "/api/abort", t, "{}").status, 202);
  nlohmann::json end = server.WaitForEnd();
  ASSERT_TRUE(end.is_object()) << server.Log();
  EXPECT_EQ(end["result"]["state"], "aborted") << end["result"]["message"];
  EXPECT_TRUE(end["result"]["arms_stowed"].get<bool>());
  EXPECT_EQ(Json(Request(server.port, "GET", "/api/files/report.json", t))["terminal_state"],
            "aborted");
  // An emergency stop: the robot stops, the mission ends robot_stopped, and nothing starts
  // again before a reset.
  ASSERT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  ASSERT_TRUE(server.WaitForEvents(1)) << server.Log();
  EXPECT_EQ(Request(server.port, "POST", "/api/estop", t, "{}").status, 200);
  end = server.WaitForEnd();
  ASSERT_TRUE(end.is_object()) << server.Log();
  EXPECT_EQ(end["result"]["state"], "robot_stopped");
  EXPECT_EQ(end["result"]["message"], "emergency stop");
  EXPECT_EQ(end["status"], "stopped");
  EXPECT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 409);
  EXPECT_EQ(Request(server.port, "POST", "/api/drive", t, R"({"turn_deg": 1})").status, 409);
  EXPECT_EQ(Request(server.port, "POST", "/api/reset", t, "{}").status, 200);
  // An abort right after the start, before the mission has its robot, still ends it.
  EXPECT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  EXPECT_EQ(Request(server.port, "POST", "/api/abort", t, "{}").status, 202);
  end = server.WaitForEnd();
  ASSERT_TRUE(end.is_object()) << server.Log();
  EXPECT_EQ(end["result"]["state"], "aborted") << end["result"]["message"];
}

// Reads server-sent events until the mission's end or 120 s; returns them.
std::vector<nlohmann::json> Watch(int port, const std::string& token) {
  std::vector<nlohmann::json> events;
  const int fd = Connect(port);
  if (fd < 0) return events;
  const std::string request =
      "GET /api/events?token=" + token + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string text;
  char buffer[4096];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    text.append(buffer, n);
    for (size_t at; (at = text.find("\n\n")) != std::string::npos; text.erase(0, at + 2)) {
      const std::string chunk = text.substr(0, at);
      const size_t data = chunk.find("data: ");
      if (data == std::string::npos || chunk.find("event: reset") != std::string::npos) continue;
      events.push_back(nlohmann::json::parse(chunk.substr(data + 6), nullptr, false));
    }
    if (!events.empty() && events.back().is_object() && events.back()["type"] == "done") break;
  }
  close(fd);
  return events;
}

TEST(Console, TwentyWatchersEachSeeTheWholeMission) {
  testing::TempDir dir;
  Server server(dir, "--pace 4");
  ASSERT_GT(server.port, 0) << server.Log();
  std::vector<std::vector<nlohmann::json>> seen(20);
  std::vector<std::thread> watchers;
  for (size_t i = 0; i < seen.size(); ++i) {
    watchers.emplace_back([&, i] { seen[i] = Watch(server.port, server.token); });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // all connected
  ASSERT_EQ(Request(server.port, "POST", "/api/start", server.token, "{}").status, 202);
  for (auto& w : watchers) w.join();
  for (size_t i = 0; i < seen.size(); ++i) {
    ASSERT_FALSE(seen[i].empty()) << i;
    EXPECT_EQ(seen[i].back()["type"], "done") << i;
    EXPECT_EQ(seen[i].back()["state"], "carried") << i;
    EXPECT_EQ(seen[i].size(), seen[0].size()) << i;  // every event, to each
    int views = 0, phases = 0;
    for (const auto& e : seen[i]) views += e["type"] == "view", phases += e["type"] == "phase";
    EXPECT_EQ(views, 4) << i;
    EXPECT_GE(phases, 8) << i;
  }
}

// A crowd of connections holds nothing E-STOP needs: with 300 idle or half-sent connections
// and 200 event streams open during a mission, an authorised E-STOP is answered before any
// of them has timed out (the server closes a half-sent request after 3 s; with CivetWeb's
// thread per connection it was answered after 25-37 s), the mission ends robot_stopped, and
// the streams in the crowd were served to its end. The latency itself is
// bench/console_estop_bench's (over the link, the answer being the controller stopped).
TEST(Console, AnEmergencyStopGetsThroughACrowdOfIdleAndStreamingConnections) {
  testing::TempDir dir;
  Server server(dir, "--pace 1");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  ASSERT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  std::vector<int> crowd;
  for (int i = 0; i < 300; ++i) {
    const int fd = Connect(server.port);
    ASSERT_GE(fd, 0) << i;
    if (i % 2 == 1) send(fd, "POST /api/estop HTTP/1.1\r\nHost: 127.0.0.1\r\nCo", 44, MSG_NOSIGNAL);
    crowd.push_back(fd);
  }
  const std::string watch = "GET /api/events?token=" + t + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  std::vector<int> streams;
  for (int i = 0; i < 200; ++i) {
    const int fd = Connect(server.port);
    ASSERT_GE(fd, 0) << i;
    send(fd, watch.data(), watch.size(), MSG_NOSIGNAL);
    streams.push_back(fd);
  }
  for (int fd : streams) {  // each stream's answer has begun: all 200 are open
    char head[16] = {};
    ASSERT_GT(recv(fd, head, sizeof head - 1, 0), 0);
    EXPECT_EQ(std::string(head).rfind("HTTP/1.1 200", 0), 0u) << head;
  }
  const auto sent = std::chrono::steady_clock::now();
  const Http estop = Request(server.port, "POST", "/api/estop", t, "{}");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  EXPECT_EQ(estop.status, 200) << estop.body;
  EXPECT_LT(seconds, 2.5) << "the E-STOP waited for the crowd to time out";
  const nlohmann::json end = server.WaitForEnd();
  EXPECT_EQ(end["status"], "stopped");
  EXPECT_EQ(end["result"]["state"], "robot_stopped") << end.dump();
  int saw_the_end = 0;
  for (int fd : streams) {
    std::string text;
    char buffer[4096];
    for (ssize_t n; text.find("\"type\":\"done\"") == std::string::npos &&
                    (n = recv(fd, buffer, sizeof buffer, 0)) > 0;) {
      text.append(buffer, static_cast<size_t>(n));
    }
    saw_the_end += text.find("robot_stopped") != std::string::npos;
    close(fd);
  }
  EXPECT_EQ(saw_the_end, 200);
  for (int fd : crowd) close(fd);
}

// The page's way to follow a mission: the events since N of run R, answered at once (no
// connection held), the whole of a new run when R is not the current one.
TEST(Console, EventsArePolledWithoutHoldingAConnection) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  const std::string& t = server.token;
  nlohmann::json first = Json(Request(server.port, "GET", "/api/events?poll=1&run=-1&since=0", t));
  ASSERT_TRUE(first.is_object());
  EXPECT_TRUE(first["reset"].get<bool>());
  EXPECT_EQ(first["run"], 0);
  EXPECT_TRUE(first["events"].empty());
  ASSERT_EQ(Request(server.port, "POST", "/api/start", t, "{}").status, 202);
  ASSERT_TRUE(server.WaitForEnd().is_object());
  const nlohmann::json all =
      Json(Request(server.port, "GET", "/api/events?poll=1&run=0&since=0", t));
  EXPECT_TRUE(all["reset"].get<bool>());  // run 1 is not the page's run 0
  EXPECT_EQ(all["run"], 1);
  ASSERT_GE(all["events"].size(), 5u);
  EXPECT_EQ(all["events"].back()["type"], "done");
  const size_t n = all["events"].size();
  const nlohmann::json rest = Json(
      Request(server.port, "GET", "/api/events?poll=1&run=1&since=" + std::to_string(n - 2), t));
  EXPECT_FALSE(rest["reset"].get<bool>());
  ASSERT_EQ(rest["events"].size(), 2u);
  EXPECT_EQ(rest["events"][1], all["events"].back());
  EXPECT_TRUE(Json(Request(server.port, "GET",
                           "/api/events?poll=1&run=1&since=" + std::to_string(n + 5), t))["events"]
                  .empty());
}

TEST(Console, AThousandMalformedRequestsLeaveItServing) {
  testing::TempDir dir;
  Server server(dir, "--pace 0");
  ASSERT_GT(server.port, 0) << server.Log();
  std::mt19937 rng(14);
  const auto bytes = [&](size_t n) {
    std::string s(n, '\0');
    for (char& c : s) c = static_cast<char>(rng() % 256);
    return s;
  };
  const std::vector<std::string> methods = {"GET",   "POST", "PUT", "HEAD", "OPTIONS",
                                            "PATCH", "BREW", "",    "G\0T", "POST /api/start"};
  const std::vector<std::string> paths = {"/",
                                          "/api/start",
                                          "/api/events",
                                          "/api/views/999.png",
                                          "/static/../../x",
                                          "//////",
                                          "/api/files/",
                                          "*",
                                          ""};
  for (int i = 0; i < 1000; ++i) {
    std::string raw;
    switch (i % 5) {
      case 0:  // random bytes
        raw = bytes(rng() % 600);
        break;
      case 1:  // a request line of random parts
        raw = methods[rng() % methods.size()] + " " + paths[rng() % paths.size()] +
              bytes(rng() % 20) + " HTTP/1.1\r\n\r\n";
        break;
      case 2:  // headers of garbage, with and without the token
        raw = "POST /api/drive HTTP/1.1\r\n" + bytes(rng() % 200) + "\r\nAuthorization: Bearer " +
              (i % 2 ? server.token : bytes(30)) +
              "\r\nContent-Length: " + std::to_string(static_cast<int>(rng() % 100) - 20) +
              "\r\n\r\n" + bytes(rng() % 80);
        break;
      case 3:  // a body shorter or longer than it says
        raw = "POST /api/start HTTP/1.1\r\nAuthorization: Bearer " + server.token +
              "\r\nContent-Length: 4000\r\n\r\n{\"seed\":";
        break;
      default:  // JSON of the wrong shape to each command
        raw =
            "POST /api/" + std::string(i % 2 ? "drive" : "start") +
            " HTTP/1.1\r\nAuthorization: Bearer " + server.token +
            "\r\nContent-Type: application/json\r\nContent-Length: 19\r\n\r\n{\"turn_deg\":[1,2]}x";
        break;
    }
    Raw(server.port, raw);
  }
  const Http state = Request(server.port, "GET", "/api/state", server.token);
  EXPECT_EQ(state.status, 200) << server.Log();
  EXPECT_TRUE(Json(state).is_object());
}

}  // namespace
}  // namespace planegrip
