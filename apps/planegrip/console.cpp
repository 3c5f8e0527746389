// planegrip serve: the operator's station, a web page served by the program (net::HttpServer).
// The operator faces the robot to the object (drive commands, the camera's view), starts the
// autonomous mission, watches it (phases, views, poses, the estimate, the end), and can abort
// it or stop the robot at once. Every request needs the token; commands are POST with JSON
// bodies. docs/console.md has the API.
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "planegrip/core/error.hpp"
#include "planegrip/core/polygon.hpp"
#include "planegrip/hw/link_robot.hpp"
#include "planegrip/hw/serial.hpp"
#include "planegrip/io/file_bytes.hpp"
#include "planegrip/io/mission_writers.hpp"
#include "planegrip/io/plane_writers.hpp"
#include "planegrip/io/png_io.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/yaml_config.hpp"
#include "planegrip/mission/mission.hpp"
#include "planegrip/net/http_server.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/sim/scene.hpp"
#include "planegrip/sim/sim_robot.hpp"

namespace planegrip::app {
namespace {

namespace fs = std::filesystem;
constexpr size_t kMaxBodyBytes = 4096;  // every command is a small JSON object
// Drive bounds: in the simulator the robot stays within this of the object's centre (the
// camera's useful range; the scenes' starts are 0.5-1 m away); over the link the drive
// commands between two missions move it at most --drive-limit in all (the operator faces it
// to the object: a script that keeps driving is stopped there, not somewhere out of sight).
constexpr double kMaxDriveFromObjectM = 3.0;
constexpr double kRadToDeg = 180.0 / M_PI;

std::atomic<bool> g_serve_stop{false};
void OnServeSignal(int) { g_serve_stop = true; }

nlohmann::json OutlineJson(const std::vector<Eigen::Vector2d>& outline) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : outline) points.push_back({p.x(), p.y()});
  return points;
}

// The token compared in time independent of where it differs.
bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::string RandomToken() {
  std::random_device device;  // the kernel's random source
  std::string token;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 32; ++i) token += hex[device() % 16];
  return token;
}

class Console;

// The arms' joints as the robot panel shows them: names, angles (deg) and efforts (N m).
nlohmann::json ArmsJson(const robot::ArmState& arms) {
  static const char* kJoint[4] = {"yaw", "shoulder", "elbow", "wrist"};
  nlohmann::json names = nlohmann::json::array(), position = nlohmann::json::array(),
                 effort = nlohmann::json::array();
  for (int side = 0; side < 2; ++side) {
    const auto& q = side == 0 ? arms.position_rad.left : arms.position_rad.right;
    const auto& e = side == 0 ? arms.effort_nm.left : arms.effort_nm.right;
    for (int j = 0; j < 4; ++j) {
      names.push_back(std::string(side == 0 ? "left " : "right ") + kJoint[j]);
      position.push_back(std::round(q[j] * kRadToDeg * 10.0) / 10.0);
      effort.push_back(std::round(e[j] * 100.0) / 100.0);
    }
  }
  return {{"names", names}, {"position_deg", position}, {"effort_nm", effort}};
}

nlohmann::json LinkHealthJson(const hw::LinkHealth& h) {
  return {{"telemetry_age_ms", std::round(h.telemetry_age_ms)},
          {"telemetry_received", h.counters.telemetry_received},
          {"setpoints_sent", h.counters.setpoints_sent},
          {"commands_retried", h.counters.commands_retried},
          {"frames_dropped", h.counters.frames_dropped},
          {"controller_frames_dropped", h.counters.controller_frames_dropped},
          {"watchdog_trips", h.counters.watchdog_trips},
          {"controller_errors", h.controller_errors},
          {"armed", h.armed},
          {"stopped", h.stopped},
          {"watchdog_tripped", h.watchdog_tripped},
          {"moving", h.moving},
          {"lost", h.lost}};
}

// The robot as the console drives it (the simulator, or the real one over the serial link):
// the operator's abort and emergency stop reach the mission through it, from the mission's
// own thread (the simulator moves only inside these calls, and the link's controller is sent
// the stop at once), and each view is shown as it arrives.
class ConsoleRobot : public robot::Robot {
 public:
  // `abort` and `estop` are the console's requests, which may come before this robot exists
  // (a request right after the start) and are read at every call.
  ConsoleRobot(robot::Robot* robot, const sim::SimRobot* sim, const hw::LinkRobot* link,
               Console* console, const std::atomic<bool>& abort, const std::atomic<bool>& estop)
      : abort(abort), estop(estop), robot_(robot), sim_(sim), link_(link), console_(console) {}
  sensor::DepthImage Observe() override;
  Pose2 MoveTo(const Pose2& target) override;
  Pose2 Odometry() const override { return robot_->Odometry(); }
  void SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) override {
    Apply();
    robot_->SetBaseVelocity(forward_m_s, yaw_rate_rad_s);
  }
  bool SetArmTargets(const kinematics::ArmPosture& q) override {
    Apply();
    return robot_->SetArmTargets(q);
  }
  robot::ArmState ReadArms() const override { return robot_->ReadArms(); }
  double ControlPeriod() const override { return robot_->ControlPeriod(); }
  bool Cycle() override {
    Apply();
    if (abort.load() && !abort_told_) {
      abort_told_ = true;  // once: the controller stops its motion, then may stow
      return false;
    }
    if (sim_ != nullptr) Pace(ControlPeriod());  // the link's robot keeps its own time
    const bool going = robot_->Cycle();
    Seen(!going);  // a stop or a lost link: told at once
    return going;
  }
  // The robot panel's snapshot: the pose, the arms and the link, at most every 100 ms
  // (`now`: whatever the time since the last).
  void Seen(bool now);
  void EmergencyStop() override { robot_->EmergencyStop(); }
  robot::RobotStop StopReason() const override {
    if (robot_->StopReason() != robot::RobotStop::kNone) return robot_->StopReason();
    return abort.load() ? robot::RobotStop::kAborted : robot::RobotStop::kNone;
  }
  std::string StopMessage() const override { return robot_->StopMessage(); }
  /// Where the robot truly is: the simulator knows; over the link, the odometry.
  Pose2 Truth() const { return sim_ != nullptr ? sim_->truth() : robot_->Odometry(); }

  const std::atomic<bool>& abort;
  const std::atomic<bool>& estop;
  double pace = 1.0;

 private:
  void Apply() {
    if (estop.load() && !estop_sent_) {
      estop_sent_ = true;
      robot_->EmergencyStop();
    }
  }
  // The simulator runs as fast as it can; for an operator to watch, each control cycle and
  // move takes its time divided by the pace (0: no waiting), cut short by an abort or stop.
  void Pace(double seconds) {
    if (!(pace > 0.0)) return;
    next_ += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(seconds / pace));
    const auto now = std::chrono::steady_clock::now();
    if (next_ < now) next_ = now;  // after a pause (a view, planning): no catching up
    while (std::chrono::steady_clock::now() < next_ && !abort.load() && !estop.load()) {
      std::this_thread::sleep_until(
          std::min(next_, std::chrono::steady_clock::now() + std::chrono::milliseconds(20)));
    }
  }
  robot::Robot* robot_;
  const sim::SimRobot* sim_;
  const hw::LinkRobot* link_;
  Console* console_;
  std::chrono::steady_clock::time_point seen_{};
  bool abort_told_ = false, estop_sent_ = false;
  std::chrono::steady_clock::time_point next_ = std::chrono::steady_clock::now();
};

// The robot of one mission (or one preview or drive): the simulator at the operator's start,
// or the real robot through a fresh connection to its controller.
struct RobotSession {
  std::unique_ptr<sim::SimRobot> sim;
  std::unique_ptr<hw::LinkRobot> link;
  robot::Robot* robot() const { return sim ? static_cast<robot::Robot*>(sim.get()) : link.get(); }
};

// The server: its settings, the robot's start (moved by the drive commands), the mission
// running or last run, and the events the pages are sent.
class Console {
 public:
  Console(const ServeOptions& options, RunSetup setup, std::string token)
      : options_(options), setup_(std::move(setup)), token_(std::move(token)) {
    start_pose_ = setup_.settings.scene.robot_start;
    detector_ = std::make_unique<perception::PlaneDetector>(setup_.settings.mission.detector);
    // Runs are numbered on from the last one in --out: a restart never reuses (and so never
    // serves as its own) an earlier run's directory.
    std::error_code error;
    static const std::regex kRun(R"(run-([0-9]{1,9}))");
    for (fs::directory_iterator it(options_.out_dir, error), end; !error && it != end;
         it.increment(error)) {
      std::smatch m;
      const std::string name = it->path().filename().string();
      if (std::regex_match(name, m, kRun)) runs_ = std::max(runs_, std::stoi(m[1]));
    }
  }
  ~Console() { JoinMission(); }
  // The server, once it listens: its port, and its event streams.
  void SetServer(net::HttpServer* server) {
    port_ = server->port();
    server_ = server;
  }

  net::HttpResponse Handle(const net::HttpRequest& request);
  // One operator controls (start, abort, drive, reset); any number watch. E-STOP is anyone's
  // who holds the token. While nobody holds the lock, commands need none (a script alone).
  struct ControlLock {
    std::string id, name;
    std::chrono::steady_clock::time_point seen;
    std::string since;  // wall-clock time it was taken, for the others' pages
  };
  void JoinMission() {
    abort_ = true;
    if (mission_.joinable()) mission_.join();
  }
  // No mission starts after this (the server is about to stop).
  void Close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  // Called from the mission's thread.
  void ViewArrived(const sensor::DepthImage& depth, const Pose2& odometry, const Pose2& truth);
  void Moved(const Pose2& target, const Pose2& odometry, const Pose2& truth);
  void Event(nlohmann::json event);
  void RobotSeen(nlohmann::json robot);

 private:
  using Request = net::HttpRequest;
  using Response = net::HttpResponse;
  static Response Reply(int status, const nlohmann::json& body);
  static Response ReplyBytes(const std::string& type, const std::vector<uint8_t>& bytes);
  bool Authorised(const Request& request) const;
  // Empty when the request may change the robot's state, else why not (the status in
  // `status`): the token in the Authorization header, a JSON body, the page's own origin.
  std::string RefusedCommand(const Request& request, int* status) const;
  // Whether a Host header names this console: the bound address, localhost on the loopback,
  // any IPv4 address when bound to all, or a name given with --allow-host.
  bool HostAllowed(const std::string& host_header) const;
  Response Static(const std::string& name);
  Response Events(const Request& request);
  Response Command(const Request& request, const nlohmann::json& body);
  Response Drive(const nlohmann::json& body, std::unique_lock<std::mutex>& lock);
  // An event to every stream and the list, with mutex_ held.
  void Append(nlohmann::json event);
  // With mutex_ held: the lock (lapsed ones dropped), and whether `request` is its holder's
  // (which keeps it alive).
  bool HoldsControl(const Request& request);
  nlohmann::json ControlJson(const Request& request);
  Response Control(const Request& request, const nlohmann::json& body);
  nlohmann::json State() const;      // with mutex_ held
  nlohmann::json RobotJson() const;  // with mutex_ held: the panel's, live over the link
  std::vector<uint8_t> Preview();
  void RunMission(unsigned seed);
  bool OverLink() const { return !options_.link.empty(); }
  // The simulator at the operator's start (with `seed`), or a connected LinkRobot; throws
  // std::runtime_error with the link's message when its controller does not answer.
  RobotSession OpenRobot(const Pose2& start, unsigned seed) const;

  const ServeOptions options_;
  const RunSetup setup_;
  const std::string token_;
  std::atomic<int> port_{0};
  std::atomic<net::HttpServer*> server_{nullptr};
  // The link's robot of the running mission, told of an emergency stop at once (not at the
  // mission's next call, which a base move may keep for seconds). Guarded by link_mutex_,
  // which the mission holds while it forgets the robot: a stop that takes the link's time
  // (up to its retries) holds up nothing else of the console.
  mutable std::mutex link_mutex_;
  hw::LinkRobot* link_robot_ = nullptr;
  mutable std::mutex mutex_;
  std::string status_ = "idle";  // idle, running, finished, stopped
  Pose2 start_pose_;
  std::vector<nlohmann::json> events_;     // of the current or last mission
  std::vector<std::string> event_chunks_;  // each as sent: serialised once, not per watcher
  std::vector<std::vector<uint8_t>> view_pngs_;
  std::string run_dir_;  // the last mission's outputs
  int runs_ = 0;
  std::thread mission_;
  // The operator's requests to the mission under way (cleared as each one starts).
  std::atomic<bool> abort_{false}, estop_{false};
  bool closing_ = false;                // mutex_
  std::optional<ControlLock> control_;  // mutex_
  // The robot panel: the last snapshot (pose, arms, link) and when it was taken (mutex_).
  nlohmann::json robot_seen_;
  std::chrono::steady_clock::time_point robot_seen_at_{};
  double link_driven_m_ = 0.0;  // over the link, since the last mission (mutex_)
  std::unique_ptr<perception::PlaneDetector> detector_;  // for the views shown (mutex_)
};

sensor::DepthImage ConsoleRobot::Observe() {
  Apply();
  sensor::DepthImage depth = robot_->Observe();
  console_->ViewArrived(depth, robot_->Odometry(), Truth());
  Seen(true);
  return depth;
}

void ConsoleRobot::Seen(bool now) {
  const auto t = std::chrono::steady_clock::now();
  if (!now && t - seen_ < std::chrono::milliseconds(100)) return;
  seen_ = t;
  nlohmann::json robot = {{"pose", PoseJson(robot_->Odometry())},
                          {"arms", ArmsJson(robot_->ReadArms())}};
  if (sim_ != nullptr) robot["truth"] = PoseJson(sim_->truth());
  if (link_ != nullptr) robot["link"] = LinkHealthJson(link_->Health());
  console_->RobotSeen(std::move(robot));
}

Pose2 ConsoleRobot::MoveTo(const Pose2& target) {
  Apply();
  const Pose2 from = robot_->Odometry();
  if (sim_ != nullptr) {  // as long as the tracks would take (the simulator moves at once)
    Pace(robot::MoveDuration(robot::PlanBaseMove(from, target), robot::BaseSpeeds{}));
  }
  if (abort.load() || estop.load()) {
    Apply();
    return from;  // stopped where it stood
  }
  const Pose2 reached = robot_->MoveTo(target);
  console_->Moved(target, robot_->Odometry(), Truth());
  Seen(true);
  return reached;
}

void Console::Event(nlohmann::json event) {
  std::lock_guard<std::mutex> lock(mutex_);
  Append(std::move(event));
}

void Console::Append(nlohmann::json event) {
  event["seq"] = static_cast<int>(events_.size());
  event_chunks_.push_back("data: " + event.dump() + "\n\n");
  if (server_ != nullptr) server_.load()->Publish(event_chunks_.back());
  events_.push_back(std::move(event));
}

void Console::ViewArrived(const sensor::DepthImage& depth, const Pose2& odometry,
                          const Pose2& truth) {
  sensor::OrganizedCloud cloud;
  sensor::BackProject(depth, setup_.sensor.camera, setup_.sensor.depth_scale_m, &cloud);
  perception::PlaneDetection detection;
  std::vector<uint8_t> png;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    detector_->Detect(cloud, &detection);
  }
  png = io::EncodeRgbPng(depth.width, depth.height, io::RenderOverlay(cloud, detection));
  int index = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    index = static_cast<int>(view_pngs_.size());
    view_pngs_.push_back(std::move(png));
  }
  Event({{"type", "view"},
         {"index", index},
         {"planes", detection.planes.size()},
         {"odometry", PoseJson(odometry)},
         {"truth", PoseJson(truth)}});
}

void Console::RobotSeen(nlohmann::json robot) {
  std::lock_guard<std::mutex> lock(mutex_);
  robot_seen_ = std::move(robot);
  robot_seen_at_ = std::chrono::steady_clock::now();
}

void Console::Moved(const Pose2& target, const Pose2& odometry, const Pose2& truth) {
  Event({{"type", "move"},
         {"target", PoseJson(target)},
         {"odometry", PoseJson(odometry)},
         {"truth", PoseJson(truth)}});
}

nlohmann::json Console::RobotJson() const {
  nlohmann::json robot = robot_seen_.is_null() ? nlohmann::json::object() : robot_seen_;
  if (!robot_seen_.is_null()) {
    const double age =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - robot_seen_at_).count();
    robot["age_s"] = std::round(age * 10.0) / 10.0;
  }
  // Over the link, while a mission holds it, the link itself (a base move keeps the mission
  // from taking snapshots for seconds); not while an E-STOP is sending (it has the lock).
  std::unique_lock<std::mutex> link(link_mutex_, std::try_to_lock);
  const bool live = link.owns_lock() && link_robot_ != nullptr;
  if (live) {
    robot["pose"] = PoseJson(link_robot_->Odometry());
    robot["arms"] = ArmsJson(link_robot_->ReadArms());
    robot["link"] = LinkHealthJson(link_robot_->Health());
    robot["age_s"] = 0.0;
  }
  if (OverLink()) robot["link_connected"] = live;  // the console connects for each mission
  return robot;
}

nlohmann::json Console::State() const {
  const sim::Scene& scene = setup_.settings.scene;
  return {{"status", status_},
          {"scene", OverLink() ? "the robot over " + options_.link : scene.name},
          {"over_link", OverLink()},
          {"start", PoseJson(start_pose_)},
          {"object_footprint",
           OverLink() ? nlohmann::json::array() : OutlineJson(sim::ObjectFootprint(scene.object))},
          {"runs", runs_},
          {"events", events_.size()},
          {"robot", RobotJson()},
          {"result", events_.empty() || events_.back()["type"] != "done" ? nlohmann::json()
                                                                         : events_.back()}};
}

net::HttpResponse Console::Reply(int status, const nlohmann::json& body) {
  Response r;
  r.status = status;
  r.headers = {{"Cache-Control", "no-store"}};
  r.body = body.dump();
  return r;
}

net::HttpResponse Console::ReplyBytes(const std::string& type, const std::vector<uint8_t>& bytes) {
  Response r;
  r.content_type = type;
  r.headers = {{"Cache-Control", "no-store"}};
  r.body.assign(bytes.begin(), bytes.end());
  return r;
}

bool Console::Authorised(const Request& request) const {
  const std::string* header = request.Header("authorization");
  if (header != nullptr && header->rfind("Bearer ", 0) == 0) {
    return SameToken(header->substr(7), token_);
  }
  if (const auto given = net::QueryValue(request.query, "token")) return SameToken(*given, token_);
  // The page's own files and streams: the browser sends the cookie the page was given.
  const std::string* cookie = request.Header("cookie");
  if (cookie != nullptr) {
    if (const auto given = net::CookieValue(*cookie, "planegrip_token")) {
      return SameToken(*given, token_);
    }
  }
  return false;
}

bool Console::HostAllowed(const std::string& host_header) const {
  static const std::regex kHost(R"(([A-Za-z0-9.-]{1,253})(:([0-9]{1,5}))?)");
  std::smatch m;
  if (!std::regex_match(host_header, m, kHost)) return false;
  if (m[3].matched && std::stoi(m[3]) != port_) return false;
  std::string name = m[1];
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const std::string bound = options_.bind.substr(0, options_.bind.rfind(':'));
  static const std::regex kIpv4(R"([0-9]{1,3}(\.[0-9]{1,3}){3})");
  const bool loopback = bound == "127.0.0.1" || bound == "localhost";
  if (name == bound || (loopback && (name == "127.0.0.1" || name == "localhost"))) return true;
  if (bound == "0.0.0.0" && std::regex_match(name, kIpv4)) return true;  // no name to rebind
  for (std::string allowed : options_.allow_hosts) {
    std::transform(allowed.begin(), allowed.end(), allowed.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (name == allowed) return true;
  }
  return false;
}

std::string Console::RefusedCommand(const Request& request, int* status) const {
  // The token in the Authorization header: a page of another origin cannot set it on a
  // request the browser sends without asking (no-cors fetch, a form, sendBeacon), while the
  // cookie and the URL's token go along with such requests.
  const std::string* header = request.Header("authorization");
  if (header == nullptr || header->rfind("Bearer ", 0) != 0 ||
      !SameToken(header->substr(7), token_)) {
    *status = 401;
    return "a command needs the token in the Authorization header (Bearer)";
  }
  // A JSON body: a form's or a beacon's content types are refused.
  const std::string* type = request.Header("content-type");
  const std::string content_type = type != nullptr ? *type : "";
  if (content_type.substr(0, content_type.find(';')) != "application/json") {
    *status = 415;
    return "a command's body must be Content-Type: application/json";
  }
  // The page's own origin, when the browser says where the request comes from.
  const std::string* origin = request.Header("origin");
  const std::string* host = request.Header("host");
  if (origin != nullptr && (host == nullptr || *origin != "http://" + *host)) {
    *status = 403;
    return "a command from another origin (" + *origin + ") is refused";
  }
  const std::string* site = request.Header("sec-fetch-site");
  if (site != nullptr && *site != "same-origin" && *site != "none") {
    *status = 403;
    return "a command from another site (Sec-Fetch-Site: " + *site + ") is refused";
  }
  return "";
}

// A file of the page: one name, letters, digits, '-', '_' and one extension, from the web
// folder only (a path that could leave it is no file of ours: 404).
net::HttpResponse Console::Static(const std::string& name) {
  static const std::regex kName(R"([A-Za-z0-9_-]{1,64}\.(html|js|css|png|svg))");
  if (!std::regex_match(name, kName)) return Reply(404, {{"error", "no such page"}});
  const fs::path path = fs::path(options_.web_root) / name;
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return Reply(404, {{"error", "no such page"}});
  const std::string ext = path.extension().string();
  const std::string type = ext == ".html"  ? "text/html; charset=utf-8"
                           : ext == ".js"  ? "text/javascript; charset=utf-8"
                           : ext == ".css" ? "text/css; charset=utf-8"
                           : ext == ".png" ? "image/png"
                                           : "image/svg+xml";
  Response r = ReplyBytes(type, io::ReadFileBytes(path.string(), 8u << 20));
  if (ext == ".html") {  // the page's scripts, styles and streams then carry the token
    r.headers.emplace_back("Set-Cookie",
                           "planegrip_token=" + token_ + "; Path=/; HttpOnly; SameSite=Strict");
  }
  return r;
}

// Server-sent events: every event of the mission from `since` on, then each as it arrives
// (the server sends what Append publishes), until the client goes or the server stops;
// `event: reset` when a new mission starts; a comment each quiet second keeps it alive.
net::HttpResponse Console::Events(const Request& request) {
  const auto number = [&](const char* name, long fallback) {
    const std::optional<std::string> text = net::QueryValue(request.query, name);
    return text ? std::strtol(text->c_str(), nullptr, 10) : fallback;
  };
  const long since = std::max(0L, number("since", 0));
  std::lock_guard<std::mutex> lock(mutex_);
  if (net::QueryValue(request.query, "poll") == std::optional<std::string>("1")) {
    // The page's way: the events since `since` of run `run`, answered at once. It holds no
    // connection open, so any number of tabs fits a browser's six connections to a host (six
    // streams held them all, and a seventh tab's E-STOP waited for ever).
    const long run = number("run", -1);
    const bool reset = run != runs_;
    nlohmann::json events = nlohmann::json::array();
    for (size_t k = reset ? 0 : static_cast<size_t>(since); k < events_.size(); ++k) {
      events.push_back(events_[k]);
    }
    return Reply(200, {{"run", runs_}, {"reset", reset}, {"events", events}});
  }
  net::HttpServer* server = server_;
  if (server == nullptr) return Reply(503, {{"error", "the server is starting"}});
  Response r;
  r.content_type = "text/event-stream";
  r.headers = {{"Cache-Control", "no-store"}};
  // Opened under mutex_, where Append publishes: no event is missed or sent twice.
  r.stream_id = server->OpenStream();
  if (r.stream_id < 0) {
    return Reply(503, {{"error", "too many event streams open (the page polls instead)"}});
  }
  for (size_t k = static_cast<size_t>(since); k < event_chunks_.size(); ++k) {
    r.body += event_chunks_[k];
  }
  return r;
}

RobotSession Console::OpenRobot(const Pose2& start, unsigned seed) const {
  RobotSession session;
  if (!OverLink()) {
    sim::Scene scene = setup_.settings.scene;
    scene.robot_start = start;
    scene.seed = seed;
    session.sim = std::make_unique<sim::SimRobot>(scene, setup_.model, setup_.sensor.camera,
                                                  setup_.settings.noise, setup_.settings.slip,
                                                  setup_.settings.physics);
    return session;
  }
  auto port = std::make_unique<hw::SerialPort>(options_.link, options_.baud);
  session.link = std::make_unique<hw::LinkRobot>(
      std::move(port), hw::SocketCamera(options_.link + ".camera"), setup_.model);
  if (!session.link->Connect()) {
    throw std::runtime_error("the robot's controller did not answer: " + session.link->message());
  }
  return session;
}

std::vector<uint8_t> Console::Preview() {
  Pose2 start;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    start = start_pose_;
  }
  // Over the link the camera alone: a preview neither connects to nor arms the controller,
  // so the page may show the camera while idle, a few frames a second.
  sensor::DepthImage depth;
  if (OverLink()) {
    depth = hw::SocketCamera(options_.link + ".camera")();
    if (depth.data.empty()) throw std::runtime_error("the robot's camera gave no frame");
  } else {
    depth = OpenRobot(start, setup_.settings.scene.seed).robot()->Observe();
  }
  sensor::OrganizedCloud cloud;
  sensor::BackProject(depth, setup_.sensor.camera, setup_.sensor.depth_scale_m, &cloud);
  perception::PlaneDetection detection;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    detector_->Detect(cloud, &detection);
  }
  return io::EncodeRgbPng(depth.width, depth.height, io::RenderOverlay(cloud, detection));
}

void Console::RunMission(unsigned seed) {
  sim::Scene scene = setup_.settings.scene;
  std::string out_dir;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    scene.robot_start = start_pose_;
    out_dir = (fs::path(options_.out_dir) / ("run-" + std::to_string(runs_))).string();
  }
  scene.seed = seed;
  nlohmann::json done = {{"type", "done"}};
  try {
    fs::create_directories(out_dir);
    const RobotSession session = OpenRobot(scene.robot_start, seed);
    {
      // An emergency stop sets estop_ before it looks for the robot here: one of the two
      // sends the stop.
      std::lock_guard<std::mutex> lock(link_mutex_);
      link_robot_ = session.link.get();
      if (link_robot_ != nullptr && estop_.load()) link_robot_->EmergencyStop();
    }
    // Whatever way the mission ends, the console forgets the link's robot before it goes.
    struct Forget {
      Console* console;
      ~Forget() {
        std::lock_guard<std::mutex> lock(console->link_mutex_);
        console->link_robot_ = nullptr;
      }
    } forget{this};
    ConsoleRobot robot(session.robot(), session.sim.get(), session.link.get(), this, abort_,
                       estop_);
    robot.pace = options_.pace;
    mission::MissionConfig config = setup_.settings.mission;
    config.on_phase = [this](const mission::PhaseRecord& phase) {
      Event({{"type", "phase"},
             {"name", phase.name},
             {"ms", phase.compute_ms},
             {"note", phase.note}});
    };
    const mission::MissionReport report = mission::RunMission(
        &robot, setup_.model, setup_.sensor.camera, setup_.sensor.depth_scale_m, config);
    robot.Seen(true);  // the robot as the mission left it
    if (session.sim) {
      WriteSimMissionOutputs(out_dir, report, scene, *session.sim, setup_.model, setup_.sensor,
                             config);
    } else {  // the host knows no truth: the report and the views, as mission --link writes
      nlohmann::json json = io::MissionReportToJson(report);
      io::WriteJson((fs::path(out_dir) / "report.json").string(), json);
      for (const auto& view : report.views) {
        io::WriteGray16Png((fs::path(out_dir) / ("view_" + view.name + "_depth.png")).string(),
                           view.depth.width, view.depth.height, view.depth.data);
      }
    }
    done["state"] = mission::to_string(report.state);
    done["message"] = report.message;
    done["arms_stowed"] = report.arms_stowed;
    done["compute_ms"] = report.compute_ms;
    // The paper's W and H: from the first view (the fused map's are beside them).
    done["estimate"] = {{"width_m", report.first_estimate.width_m},
                        {"height_m", report.first_estimate.height_m},
                        {"fused_width_m", report.fused_estimate.width_m},
                        {"fused_height_m", report.fused_estimate.height_m}};
    nlohmann::json faces = nlohmann::json::array();
    for (int face : report.fused_estimate.faces) {
      std::vector<Eigen::Vector2d> outline;
      for (const auto& h : report.fused_planes[face].hull_W) outline.push_back(h.head<2>());
      faces.push_back(OutlineJson(outline));
    }
    done["fused_faces"] = faces;
    done["grip_pose"] = report.grip.status == planning::GripStatus::kOk ? PoseJson(report.grip.X_WR)
                                                                        : nlohmann::json();
    // Where the carry took the robot: from the grip pose R, carry_m along its heading (the
    // report's final pose is R's, paired with the simulator's truth there).
    if (report.state == mission::MissionState::kCarried) {
      Pose2 end = report.grip_pose_believed;
      end.position_m += report.motion.config.carry_m *
                        Eigen::Vector2d(std::cos(end.yaw_rad), std::sin(end.yaw_rad));
      done["carry_end"] = PoseJson(end);
    }
    nlohmann::json files = nlohmann::json::array();
    for (const auto& entry : fs::directory_iterator(out_dir)) {
      files.push_back(entry.path().filename().string());
    }
    std::sort(files.begin(), files.end());
    done["files"] = files;
  } catch (const std::exception& e) {  // a mission's failure never takes the server down
    done["state"] = "error";
    done["message"] = std::string("the mission failed: ") + e.what();
  }
  // The end, the status and the outputs at once: a start that sees the status sees the end.
  // An emergency stop that came at any time during the mission, its last moment included,
  // keeps the console stopped until a reset.
  std::lock_guard<std::mutex> lock(mutex_);
  run_dir_ = out_dir;
  status_ = estop_.load() ? "stopped" : "finished";
  Append(std::move(done));
}

bool Console::HoldsControl(const Request& request) {
  if (!control_) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now - control_->seen > std::chrono::duration<double>(options_.control_lapse_s)) {
    control_.reset();  // its holder has sent nothing for the lapse: gone
    return false;
  }
  const std::string* given = request.Header("x-planegrip-control");
  if (given == nullptr || !SameToken(*given, control_->id)) return false;
  control_->seen = now;
  return true;
}

nlohmann::json Console::ControlJson(const Request& request) {
  const bool yours = HoldsControl(request);
  if (!control_) return {{"held", false}};
  return {{"held", true}, {"by", control_->name}, {"since", control_->since}, {"yours", yours}};
}

// POST /api/control: {"take": true, "name": "...", "force": false} or {"release": true}.
net::HttpResponse Console::Control(const Request& request, const nlohmann::json& body) {
  const bool yours = HoldsControl(request);
  if (body.value("release", false) == true) {
    if (!yours) return Reply(409, {{"error", "this page does not hold control"}});
    control_.reset();
    return Reply(200, {{"control", ControlJson(request)}});
  }
  if (!body.contains("take") || body["take"] != true) {
    return Reply(400, {{"error", "give {\"take\": true} or {\"release\": true}"}});
  }
  if (body.contains("name") &&
      (!body["name"].is_string() || body["name"].get<std::string>().empty() ||
       body["name"].get<std::string>().size() > 40)) {
    return Reply(400, {{"error", "name: a text of 1 to 40 characters"}});
  }
  const bool force = body.value("force", false) == true;
  if (control_ && !yours && !force) {
    return Reply(409, {{"error", "controlled by " + control_->name + " since " + control_->since +
                                     " (take it over with \"force\": true)"}});
  }
  ControlLock taken;
  taken.id = RandomToken();
  taken.name = body.value("name", std::string("an operator"));
  taken.seen = std::chrono::steady_clock::now();
  const std::time_t now = std::time(nullptr);
  char since[16];
  std::strftime(since, sizeof since, "%H:%M:%S", std::localtime(&now));
  taken.since = since;
  control_ = taken;
  return Reply(200, {{"control",
                      {{"held", true},
                       {"by", taken.name},
                       {"since", taken.since},
                       {"yours", true},
                       {"id", taken.id}}}});
}

// POST /api/drive, with mutex_ held in `lock` (released before the link's robot moves):
// {"forward_m": d} or {"turn_deg": a}, one of them, a small step, bounded by the scene or,
// over the link, by --drive-limit between missions.
net::HttpResponse Console::Drive(const nlohmann::json& body, std::unique_lock<std::mutex>& lock) {
  // {"forward_m": d} or {"turn_deg": a}: one of them, small steps.
  const bool forward = body.contains("forward_m"), turn = body.contains("turn_deg");
  const char* key = forward ? "forward_m" : "turn_deg";
  if (forward == turn || !body[key].is_number() || !std::isfinite(body[key].get<double>()) ||
      std::abs(body[key].get<double>()) > (forward ? 0.5 : 90.0)) {
    return Reply(400, {{"error", "give forward_m in [-0.5, 0.5] or turn_deg in [-90, 90]"}});
  }
  if (OverLink()) {  // the real robot moves: its odometry is the next mission's frame
    const double step = body[key].get<double>();
    if (forward && link_driven_m_ + std::abs(step) > options_.link_drive_limit_m + 1e-9) {
      char why[200];
      std::snprintf(why, sizeof why,
                    "drive: at most %.2f m in all between missions over the link (%.2f m "
                    "driven): start a mission, or go to the robot",
                    options_.link_drive_limit_m, link_driven_m_);
      return Reply(409, {{"error", why}});
    }
    if (forward) link_driven_m_ += std::abs(step);
    lock.unlock();
    try {
      const RobotSession session = OpenRobot(Pose2{}, 0);
      const Pose2 at = session.robot()->Odometry();
      const Pose2 to =
          forward ? at * Pose2{{step, 0.0}, 0.0} : at * Pose2{{0, 0}, step / kRadToDeg};
      return Reply(200, {{"moved_to", PoseJson(session.robot()->MoveTo(to))}});
    } catch (const std::exception& e) {
      return Reply(503, {{"error", e.what()}});
    }
  }
  Pose2 moved = start_pose_;
  if (forward) {
    moved.position_m +=
        body[key].get<double>() * Eigen::Vector2d(std::cos(moved.yaw_rad), std::sin(moved.yaw_rad));
  } else {
    moved.yaw_rad = WrapAngle(moved.yaw_rad + body[key].get<double>() / kRadToDeg);
  }
  const Eigen::Vector2d object =
      PolygonCentroid(sim::ObjectFootprint(setup_.settings.scene.object));
  if ((moved.position_m - object).norm() > kMaxDriveFromObjectM) {
    return Reply(409, {{"error", "drive: the robot would be more than 3 m from the object"}});
  }
  sim::Scene check = setup_.settings.scene;
  check.robot_start = moved;
  try {
    sim::CheckSceneAgainstRobot(check, setup_.model, "drive");
  } catch (const InputError&) {
    return Reply(409, {{"error", "the robot would run into the object"}});
  }
  start_pose_ = moved;
  return Reply(200, {{"start", PoseJson(start_pose_)}});
}

net::HttpResponse Console::Command(const Request& request, const nlohmann::json& body) {
  const std::string& path = request.path;
  std::unique_lock<std::mutex> lock(mutex_);
  const bool running = status_ == "running";
  if (path == "/api/control") return Control(request, body);
  // Everything but E-STOP is the controlling operator's, when one holds the lock.
  if (path != "/api/estop" && !HoldsControl(request) && control_) {
    return Reply(423, {{"error", "controlled by " + control_->name + " since " + control_->since +
                                     ": take control first (POST /api/control)"}});
  }
  if (path == "/api/start") {
    if (running) return Reply(409, {{"error", "a mission is running"}});
    if (closing_) return Reply(503, {{"error", "the console is stopping"}});
    if (status_ == "stopped") {
      return Reply(409, {{"error", "emergency-stopped: reset first (POST /api/reset)"}});
    }
    unsigned seed = setup_.settings.scene.seed;
    if (body.contains("seed")) {
      if (!body["seed"].is_number_unsigned() || body["seed"].get<uint64_t>() > 4294967295ull) {
        return Reply(400, {{"error", "seed must be an integer in [0, 2^32)"}});
      }
      seed = body["seed"].get<unsigned>();
    }
    status_ = "running";
    link_driven_m_ = 0.0;
    const int run = ++runs_;
    abort_ = false;
    estop_ = false;
    events_.clear();
    event_chunks_.clear();
    view_pngs_.clear();
    if (server_ != nullptr) server_.load()->Publish("event: reset\ndata: {}\n\n");
    lock.unlock();
    if (mission_.joinable()) mission_.join();
    mission_ = std::thread(&Console::RunMission, this, seed);
    return Reply(202, {{"status", "running"}, {"run", run}});
  }
  if (path == "/api/abort") {
    if (!running) return Reply(409, {{"error", "no mission is running"}});
    abort_ = true;
    return Reply(202, {{"status", "aborting"}});
  }
  if (path == "/api/estop") {
    // Latched until a reset, whenever it comes: while idle, running, or as a mission ends
    // (the mission's end reads estop_ under this lock and keeps the status stopped).
    estop_ = true;
    if (!running) status_ = "stopped";
    lock.unlock();
    // Now, from this thread (the server's urgent lane), and outside mutex_: the link's STOP
    // may wait for its acknowledgement while the page goes on reading the state.
    std::lock_guard<std::mutex> link_lock(link_mutex_);
    if (link_robot_ != nullptr) link_robot_->EmergencyStop();
    return Reply(200, {{"status", "stopped"}});
  }
  if (path == "/api/reset") {
    if (running) return Reply(409, {{"error", "a mission is running"}});
    status_ = "idle";
    estop_ = false;
    return Reply(200, {{"status", "idle"}});
  }
  if (path == "/api/drive") {
    if (running) return Reply(409, {{"error", "a mission is running"}});
    if (status_ == "stopped") return Reply(409, {{"error", "emergency-stopped: reset first"}});
    return Drive(body, lock);
  }
  return Reply(404, {{"error", "no such command"}});
}

net::HttpResponse Console::Handle(const Request& request) {
  // A Host that is not this console's: a page of a rebound DNS name. Nothing is served.
  const std::string* host = request.Header("host");
  if (host == nullptr || !HostAllowed(*host)) {
    return Reply(421, {{"error", "this console does not answer to that Host (see --allow-host)"}});
  }
  if (!Authorised(request)) {
    if (request.method == "GET" && (request.path == "/" || request.path == "/index.html")) {
      // The page itself says so, for a browser opened without the token.
      static const std::string page =
          "<!doctype html><title>planegrip: access refused</title><h1>Access refused</h1>"
          "<p id=refused>This console needs its token: open the URL that <code>planegrip "
          "serve</code> printed (it ends in <code>?token=...</code>).</p>";
      Response r;
      r.status = 401;
      r.content_type = "text/html; charset=utf-8";
      r.body = page;
      return r;
    }
    return Reply(401, {{"error", "a missing or wrong token"}});
  }
  if (request.method == "GET") {
    if (request.path == "/api/events") {  // the holder's polls keep its lock alive
      std::lock_guard<std::mutex> lock(mutex_);
      HoldsControl(request);
    }
    if (request.path == "/" || request.path == "/index.html") return Static("index.html");
    if (request.path.rfind("/static/", 0) == 0) return Static(request.path.substr(8));
    if (request.path == "/api/state") {
      std::lock_guard<std::mutex> lock(mutex_);
      nlohmann::json state = State();
      state["control"] = ControlJson(request);
      return Reply(200, state);
    }
    if (request.path == "/api/events") return Events(request);
    if (request.path == "/api/preview.png") {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (status_ == "running") return Reply(409, {{"error", "a mission is running"}});
      }
      try {
        return ReplyBytes("image/png", Preview());
      } catch (const std::runtime_error& e) {  // the link's robot did not answer
        return Reply(503, {{"error", e.what()}});
      }
    }
    static const std::regex kView(R"(/api/views/([0-9]{1,3})\.png)");
    std::smatch m;
    if (std::regex_match(request.path, m, kView)) {
      std::vector<uint8_t> png;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        const size_t k = std::stoul(m[1]);
        if (k < view_pngs_.size()) png = view_pngs_[k];
      }
      if (png.empty()) return Reply(404, {{"error", "no such view"}});
      return ReplyBytes("image/png", png);
    }
    static const std::regex kFile(R"(/api/files/([A-Za-z0-9_-]{1,64}\.(json|png|svg|ply|csv)))");
    if (std::regex_match(request.path, m, kFile)) {
      std::string dir;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (status_ != "running") dir = run_dir_;
      }
      const fs::path path = fs::path(dir) / m[1].str();
      std::error_code error;
      if (dir.empty() || !fs::is_regular_file(path, error)) {
        return Reply(404, {{"error", "no such file of the last mission"}});
      }
      const std::string ext = m[2];
      const std::string type = ext == "json"  ? "application/json"
                               : ext == "png" ? "image/png"
                               : ext == "svg" ? "image/svg+xml"
                                              : "text/plain";
      return ReplyBytes(type, io::ReadFileBytes(path.string(), 64u << 20));
    }
    return Reply(404, {{"error", "no such path"}});
  }
  if (request.method != "POST") return Reply(405, {{"error", "GET or POST only"}});
  if (request.path.rfind("/api/", 0) != 0) return Reply(404, {{"error", "no such command"}});
  int refused_status = 0;
  const std::string refused = RefusedCommand(request, &refused_status);
  if (!refused.empty()) return Reply(refused_status, {{"error", refused}});
  // The body's size was bounded by the server (413 beyond kMaxBodyBytes).
  const nlohmann::json json = request.body.empty()
                                  ? nlohmann::json::object()
                                  : nlohmann::json::parse(request.body, nullptr, false);
  if (json.is_discarded() || !json.is_object()) {
    return Reply(400, {{"error", "the body must be a JSON object"}});
  }
  return Command(request, json);
}

}  // namespace

int RunServe(const ServeOptions& options) {
  RunSetup setup;
  if (options.link.empty()) {
    if (options.scene_file.empty()) throw InputError("serve needs --scene FILE or --link PATH");
    setup = LoadRunSetup(options.scene_file, options.robot_file);
  } else {  // the host knows no scene: the robot and its sensor
    if (!options.scene_file.empty()) {
      throw InputError("serve --link: the host knows no scene; give --link PATH without --scene");
    }
    setup.model =
        io::LoadRobotModel(options.robot_file.empty() ? kDefaultRobotFile : options.robot_file);
    setup.sensor = io::LoadDepthSensorConfig(options.camera_file.empty() ? kDefaultSensorFile
                                                                         : options.camera_file);
    setup.settings.scene.name = "link";
    hw::SerialPort check(options.link, options.baud);  // the device's errors name it, now
  }
  // host:port; anything but the loopback is said out loud.
  static const std::regex kBind(R"(([0-9.]{7,15}|localhost):([0-9]{1,5}))");
  std::smatch bind;
  if (!std::regex_match(options.bind, bind, kBind) || std::stoi(bind[2]) > 65535) {
    throw InputError("--bind: expected HOST:PORT (an IPv4 address), not '" + options.bind + "'");
  }
  const std::string host = bind[1] == "localhost" ? "127.0.0.1" : bind[1].str();
  std::string token;
  if (!options.token_file.empty()) {
    const std::vector<uint8_t> bytes = io::ReadFileBytes(options.token_file, 4096);
    token.assign(bytes.begin(), bytes.end());
    while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back())))
      token.pop_back();
    if (token.size() < 16 || token.size() > 100 ||
        !std::all_of(token.begin(), token.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
        })) {
      throw InputError(options.token_file +
                       ": a token of 16 to 100 letters, digits, '-' or '_' on one line");
    }
  } else {
    token = RandomToken();
  }
  std::error_code error;
  if (!fs::is_regular_file(fs::path(options.web_root) / "index.html", error)) {
    throw InputError("--web-root: " + options.web_root + " holds no index.html");
  }
  fs::create_directories(options.out_dir, error);
  if (error) throw InputError(options.out_dir + ": cannot create (" + error.message() + ")");

  Console console(options, setup, token);
  // Every connection is a descriptor: the soft limit raised to the hard one (up to 8192), so
  // that the server's connection limit, not the process's, decides (docs/console.md).
  rlimit files{};
  if (getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
    files.rlim_cur = std::min<rlim_t>(files.rlim_max, 8192);
    setrlimit(RLIMIT_NOFILE, &files);
  }
  net::HttpServerConfig server_config;
  server_config.host = host;
  server_config.port = std::stoi(bind[2]);
  server_config.limits.max_body_bytes = kMaxBodyBytes;
  const std::string ports = host + ":" + bind[2].str();
  std::unique_ptr<net::HttpServer> server;
  try {
    server = std::make_unique<net::HttpServer>(
        server_config, [&console](const net::HttpRequest& r) { return console.Handle(r); },
        [](const net::HttpRequest& r) {  // E-STOP and abort: ahead of anything slow
          return r.method == "POST" && (r.path == "/api/estop" || r.path == "/api/abort");
        });
  } catch (const std::runtime_error& e) {
    throw InputError("--bind: " + std::string(e.what()) + " (in use, or not this machine's)");
  }
  console.SetServer(server.get());
  struct {
    int port;
  } port{server->port()};
  if (host != "127.0.0.1") {
    std::fprintf(stderr,
                 "planegrip serve: warning: listening on %s, not only this machine: anyone "
                 "who reaches it with the token can drive the robot\n",
                 host.c_str());
  }
  std::printf("planegrip console for %s: http://%s:%d/?token=%s\n",
              options.link.empty() ? setup.settings.scene.name.c_str() : options.link.c_str(),
              host == "0.0.0.0" ? "127.0.0.1" : host.c_str(), port.port, token.c_str());
  std::fflush(stdout);
  g_serve_stop = false;
  std::signal(SIGINT, OnServeSignal);
  std::signal(SIGTERM, OnServeSignal);
  while (!g_serve_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  console.Close();
  console.JoinMission();
  server->Stop();
  std::printf("planegrip serve: stopped\n");
  return 0;
}

}  // namespace planegrip::app
