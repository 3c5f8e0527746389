#include "planegrip/hw/link_robot.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "planegrip/io/robot_loader.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::hw {
namespace {

using link::MessageType;
using Clock = std::chrono::steady_clock;

kinematics::RobotModel Model() {
  return io::LoadRobotModel(PLANEGRIP_SOURCE_DIR "/config/robot/planegrip_quadruped.urdf");
}

// The controller's end of the link, scripted: it streams TELEMETRY every 10 ms (its clock
// advancing by 10 ms, what `telemetry` holds, altered by `alter` when set) and answers each
// command as `answer` says (by default as a controller would: HELLO_ACK echoing the seq, ACK
// ok, a MOVE done at once). Every frame the host sent is recorded.
class Peer {
 public:
  struct Received {
    uint8_t type, seq;
  };
  // Returns whether to answer the frame the usual way.
  using Answer = std::function<bool(const link::Frame&, Peer*)>;

  Peer() {
    int fds[2];
    EXPECT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
    host_fd = fds[0];
    fd_ = fds[1];
    const kinematics::ArmPosture stowed = kinematics::StowedPosture();
    for (int j = 0; j < link::kJoints; ++j) {
      telemetry.joint_position[j] = static_cast<int16_t>(std::lround(stowed.left[j % 4] * 1e4));
    }
  }
  ~Peer() {
    quit_ = true;
    if (thread_.joinable()) thread_.join();
    close(fd_);
  }
  void Start() {
    thread_ = std::thread([this] { Run(); });
  }

  void Send(MessageType type, uint8_t seq, const uint8_t* body, size_t n) {
    uint8_t frame[link::kMaxEncoded];
    const size_t length =
        link::EncodeFrame(static_cast<uint8_t>(type), seq, body, n, frame, sizeof frame);
    // The host may have gone (a test's end): no SIGPIPE, and nothing to report.
    (void)!send(fd_, frame, length, MSG_NOSIGNAL);
  }
  void SendAck(uint8_t seq, uint8_t type, link::AckResult result) {
    link::Ack ack;
    ack.seq = seq, ack.type = type, ack.result = result;
    uint8_t body[link::kMaxBody];
    Send(MessageType::kAck, seq_++, body, link::Encode(ack, body));
  }
  std::vector<Received> Commands() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<Received> out;
    for (const Received& r : received) {
      if (r.type != static_cast<uint8_t>(MessageType::kSetpoint)) out.push_back(r);
    }
    return out;
  }

  int host_fd = -1;
  std::mutex mutex;  // guards everything below
  link::Telemetry telemetry;
  std::function<void(link::Telemetry*)> alter;
  Answer answer;
  std::vector<Received> received;
  int moves = 0;
  std::atomic<bool> silent{false};  // stops sending anything

 private:
  void Handle(const link::Frame& f) {
    std::unique_lock<std::mutex> lock(mutex);
    received.push_back({f.type, f.seq});
    if (f.type == static_cast<uint8_t>(MessageType::kSetpoint)) return;
    if (answer) {
      Answer a = answer;
      lock.unlock();
      if (!a(f, this)) return;
      lock.lock();
    }
    if (f.type == static_cast<uint8_t>(MessageType::kHello)) {
      link::HelloAck h;
      h.watchdog_ms = 200;
      h.hello_seq = f.seq;
      uint8_t body[link::kMaxBody];
      lock.unlock();
      Send(MessageType::kHelloAck, seq_++, body, link::Encode(h, body));
      return;
    }
    if (f.type == static_cast<uint8_t>(MessageType::kArm)) telemetry.flags |= link::kArmed;
    if (f.type == static_cast<uint8_t>(MessageType::kMove)) {
      link::Move m;
      if (link::Decode(f.body, f.body_length, &m)) telemetry.move_done = m.move_id;
      ++moves;
    }
    lock.unlock();
    SendAck(f.seq, f.type, link::AckResult::kOk);
  }
  void Run() {
    link::FrameDecoder decoder(link::BodyLength);
    link::Frame frame;
    auto next = Clock::now();
    uint8_t buffer[512];
    while (!quit_) {
      if (Clock::now() >= next && !silent) {
        next += std::chrono::milliseconds(10);
        link::Telemetry t;
        {
          std::lock_guard<std::mutex> lock(mutex);
          telemetry.time_ms += 10;
          if (alter) alter(&telemetry);
          t = telemetry;
        }
        uint8_t body[link::kMaxBody];
        Send(MessageType::kTelemetry, seq_++, body, link::Encode(t, body));
      }
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 2) <= 0) continue;
      const ssize_t n = read(fd_, buffer, sizeof buffer);
      for (ssize_t i = 0; i < n; ++i) {
        if (decoder.Push(buffer[i], &frame)) Handle(frame);
      }
    }
  }

  int fd_ = -1;
  uint8_t seq_ = 0;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

std::unique_ptr<LinkRobot> Robot(Peer* peer, DepthCamera camera = {}) {
  return std::make_unique<LinkRobot>(std::make_unique<SerialPort>(peer->host_fd), camera, Model());
}

// Waits (up to 2 s) until `done`; true if it came.
bool WaitFor(const std::function<bool()>& done) {
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (!done()) {
    if (Clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// Protocol version 2: acknowledged commands have their own counter, +1 per new command,
// whatever setpoints went between; so no new command can repeat the last one's seq (which
// the controller would take as its resend, acknowledge and drop).
TEST(LinkRobot, EachNewCommandTakesTheNextCommandSeqWhateverWentBetween) {
  Peer peer;
  peer.Start();
  auto dut = Robot(&peer);
  ASSERT_TRUE(dut->Connect()) << dut->message();
  for (int k = 0; k < 12; ++k) {
    dut->MoveTo({{0.01 * k, 0.0}, 0.0});
    for (int c = 0; c < k; ++c) ASSERT_TRUE(dut->Cycle());  // setpoints in between
  }
  const std::vector<Peer::Received> commands = peer.Commands();
  ASSERT_EQ(commands.size(), 14u);  // HELLO, ARM, 12 MOVEs: none resent
  for (size_t i = 1; i < commands.size(); ++i) {
    EXPECT_EQ(static_cast<uint8_t>(commands[i].seq), static_cast<uint8_t>(commands[i - 1].seq + 1))
        << "command " << i;
  }
  EXPECT_EQ(commands[0].type, static_cast<uint8_t>(MessageType::kHello));
  EXPECT_EQ(commands[1].type, static_cast<uint8_t>(MessageType::kArm));
  std::lock_guard<std::mutex> lock(peer.mutex);
  EXPECT_EQ(peer.moves, 12);
}

// An ACK counts only for the command in flight: its seq and its type. Another seq of the
// same type, or the same seq of another type, is ignored, and the command is resent.
TEST(LinkRobot, AnAckForAnotherSeqOrTypeIsNotTaken) {
  for (const bool wrong_seq : {true, false}) {
    Peer peer;
    int wrong_answers = 0;
    peer.answer = [&](const link::Frame& f, Peer* p) {
      if (f.type != static_cast<uint8_t>(MessageType::kMove) || wrong_answers > 0) return true;
      ++wrong_answers;
      if (wrong_seq) {
        p->SendAck(static_cast<uint8_t>(f.seq + 1), f.type, link::AckResult::kOk);
      } else {
        p->SendAck(f.seq, static_cast<uint8_t>(MessageType::kArm), link::AckResult::kOk);
      }
      return false;  // and no true answer to this send
    };
    peer.Start();
    auto dut = Robot(&peer);
    ASSERT_TRUE(dut->Connect()) << dut->message();
    dut->MoveTo({{0.05, 0.0}, 0.0});
    EXPECT_EQ(dut->StopReason(), robot::RobotStop::kNone) << dut->message();
    EXPECT_EQ(dut->counters().commands_retried, 1u) << (wrong_seq ? "another seq" : "another type");
    const std::vector<Peer::Received> commands = peer.Commands();
    ASSERT_EQ(commands.size(), 4u);  // HELLO, ARM, MOVE, the MOVE resent with its seq
    EXPECT_EQ(commands[3].seq, commands[2].seq);
  }
}

// A HELLO_ACK answers the HELLO whose seq it echoes; one that echoes another is not taken,
// and the host gives up after its 11 sends.
TEST(LinkRobot, AHelloAckMustEchoTheHellosSeq) {
  Peer peer;
  peer.answer = [](const link::Frame& f, Peer* p) {
    if (f.type != static_cast<uint8_t>(MessageType::kHello)) return true;
    link::HelloAck h;
    h.hello_seq = static_cast<uint8_t>(f.seq + 7);
    uint8_t body[link::kMaxBody];
    p->Send(MessageType::kHelloAck, 0, body, link::Encode(h, body));
    return false;
  };
  peer.Start();
  auto dut = Robot(&peer);
  EXPECT_FALSE(dut->Connect());
  EXPECT_EQ(dut->StopReason(), robot::RobotStop::kLinkLost);
  EXPECT_NE(dut->message().find("11 tries"), std::string::npos) << dut->message();
  EXPECT_EQ(peer.Commands().size(), 11u);
}

// Telemetry the robot could not have sent is a link fault: the host sends STOP, gives the
// link up (link_lost, with the reason), and believes none of it.
TEST(LinkRobot, ImplausibleTelemetryIsALinkFault) {
  struct Case {
    const char* what;
    std::function<void(link::Telemetry*)> alter;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {"odometry jumps 2147 m", [](link::Telemetry* t) { t->x_um = t->y_um = INT32_MIN; },
       "odometry moved"},
      {"odometry creeps at 2 m/s", [](link::Telemetry* t) { t->x_um += 20000; }, "odometry moved"},
      {"yaw spins at 4 rad/s", [](link::Telemetry* t) { t->yaw_urad += 40000; }, "odometry turned"},
      {"a joint at +3.2767 rad", [](link::Telemetry* t) { t->joint_position[1] = 32767; },
       "beyond its limits"},
      {"an effort of 32.8 N m", [](link::Telemetry* t) { t->joint_effort[2] = 32767; }, "effort"},
      {"an old frame replayed (its clock 5 s back)", [](link::Telemetry* t) { t->time_ms -= 5010; },
       "clock"},
      {"the clock stands still", [](link::Telemetry* t) { t->time_ms -= 10; }, "clock"},
  };
  for (const Case& k : cases) {
    Peer peer;
    peer.Start();
    auto dut = Robot(&peer);
    ASSERT_TRUE(dut->Connect()) << dut->message();
    ASSERT_TRUE(dut->Cycle());
    const Pose2 before = dut->Odometry();
    bool once = true;
    {
      std::lock_guard<std::mutex> lock(peer.mutex);
      peer.alter = [&](link::Telemetry* t) {
        if (once || std::string(k.what).find("creeps") != std::string::npos ||
            std::string(k.what).find("spins") != std::string::npos) {
          k.alter(t);
        }
        once = false;
      };
    }
    const auto start = Clock::now();
    ASSERT_TRUE(WaitFor([&] { return dut->StopReason() != robot::RobotStop::kNone; })) << k.what;
    EXPECT_LT(Clock::now() - start, std::chrono::milliseconds(250)) << k.what;
    EXPECT_EQ(dut->StopReason(), robot::RobotStop::kLinkLost) << k.what;
    EXPECT_NE(dut->message().find("implausible"), std::string::npos) << dut->message();
    EXPECT_NE(dut->message().find(k.reason), std::string::npos) << k.what << ": " << dut->message();
    EXPECT_FALSE(dut->Cycle());
    // Nothing of it was believed, and the robot was told to stop.
    EXPECT_LT((dut->Odometry().position_m - before.position_m).norm(), 0.02) << k.what;
    ASSERT_TRUE(WaitFor([&] {
      for (const auto& c : peer.Commands()) {
        if (c.type == static_cast<uint8_t>(MessageType::kStop)) return true;
      }
      return false;
    })) << k.what;
  }
}

// Telemetry as the robot sends it is believed: a base driving at 0.3 m/s, arms at their
// limits, efforts at 20 N m, frames lost on the way (the clock steps 30 ms).
TEST(LinkRobot, PlausibleTelemetryIsBelieved) {
  Peer peer;
  int k = 0;
  peer.alter = [&](link::Telemetry* t) {
    t->x_um += 3000;  // 0.3 m/s
    t->joint_effort[1] = (k % 2) ? 20000 : -20000;
    t->joint_position[2] = 26180;  // the elbow's limit, 2.618 rad
    if (++k % 5 == 0) t->time_ms += 20;
  };
  peer.Start();
  auto dut = Robot(&peer);
  ASSERT_TRUE(dut->Connect()) << dut->message();
  for (int c = 0; c < 50; ++c) ASSERT_TRUE(dut->Cycle()) << dut->message();
  EXPECT_EQ(dut->StopReason(), robot::RobotStop::kNone);
  EXPECT_GT(dut->Odometry().position_m.x(), 0.1);
}

// Telemetry that came before the HELLO_ACK is not believed, nor checked: a serial line or a
// pty holds frames the controller sent while no host read, seconds older than the ones after
// the handshake (the console's second connection to the emulator saw its clock "go from
// 1679 to 5012 ms" and gave the link up before its first drive).
TEST(LinkRobot, TelemetryBufferedBeforeTheHandshakeIsNotHeldAgainstTheController) {
  Peer peer;
  peer.answer = [](const link::Frame& f, Peer* p) {
    if (f.type == static_cast<uint8_t>(MessageType::kHello)) {
      std::lock_guard<std::mutex> lock(p->mutex);
      p->telemetry.time_ms += 4000;  // the frames after the handshake: 4 s later,
      p->telemetry.x_um += 1500000;  // and the base 1.5 m on (driven while no host read)
    }
    return true;
  };
  peer.Start();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // old frames wait in the socket
  auto dut = Robot(&peer);
  ASSERT_TRUE(dut->Connect()) << dut->message();
  for (int c = 0; c < 20; ++c) ASSERT_TRUE(dut->Cycle()) << dut->message();
  EXPECT_EQ(dut->StopReason(), robot::RobotStop::kNone) << dut->message();
  EXPECT_NEAR(dut->Odometry().position_m.x(), 1.5, 1e-6);
}

// A target behind the robot is reached backing up: one MOVE with a negative distance and no
// turns (turning round twice took the console's "back 5 cm" 13 s).
TEST(LinkRobot, ATargetBehindIsReachedBackingUp) {
  Peer peer;
  std::vector<link::Move> moves;
  peer.answer = [&](const link::Frame& f, Peer*) {
    link::Move m;
    if (f.type == static_cast<uint8_t>(MessageType::kMove) &&
        link::Decode(f.body, f.body_length, &m)) {
      moves.push_back(m);
    }
    return true;
  };
  peer.Start();
  auto dut = Robot(&peer);
  ASSERT_TRUE(dut->Connect()) << dut->message();
  dut->MoveTo(Pose2{{-0.05, 0.0}, 0.0});
  // (the scripted peer's odometry stays at the origin)
  dut->MoveTo(Pose2{{0.30, 0.0}, 0.0});    // ahead: forward
  dut->MoveTo(Pose2{{-0.20, 0.02}, 0.0});  // behind and a little aside: back, turns small
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_EQ(moves[0].distance_um, -50000);
  EXPECT_EQ(moves[0].first_turn_urad, 0);
  EXPECT_EQ(moves[0].last_turn_urad, 0);
  EXPECT_GT(moves[1].distance_um, 0);
  EXPECT_LT(moves[2].distance_um, 0);
  EXPECT_LT(std::abs(moves[2].first_turn_urad), 300000);
  EXPECT_LT(std::abs(moves[2].last_turn_urad), 300000);
}

// Setpoints at the control rate (100 Hz) whenever the host is armed, the mission cycling or
// not (moving and looking it does not): over a second of each, at least 80 of the 100 (a
// bound loose enough for a loaded machine; the heartbeat's skip gave 59).
TEST(LinkRobot, SetpointsGoAtTheControlRateWhetherTheMissionCyclesOrNot) {
  Peer peer;
  peer.Start();
  auto dut = Robot(&peer);
  ASSERT_TRUE(dut->Connect()) << dut->message();
  const auto setpoints = [&] {
    std::lock_guard<std::mutex> lock(peer.mutex);
    return std::count_if(peer.received.begin(), peer.received.end(), [](const Peer::Received& r) {
      return r.type == static_cast<uint8_t>(MessageType::kSetpoint);
    });
  };
  const long idle_start = setpoints();
  std::this_thread::sleep_for(std::chrono::seconds(1));  // the mission waits (a move, a view)
  const long idle = setpoints() - idle_start;
  const long cycling_start = setpoints();
  const auto end = Clock::now() + std::chrono::seconds(1);
  while (Clock::now() < end) ASSERT_TRUE(dut->Cycle());
  const long cycling = setpoints() - cycling_start;
  EXPECT_GE(idle, 80) << "setpoints in a second while the mission waits";
  EXPECT_LE(idle, 110);
  EXPECT_GE(cycling, 80) << "setpoints in a second while it cycles";
  // (No upper bound while cycling: each Cycle() sends one as its telemetry arrives, and this
  // test's peer, late on a loaded machine, catches up on its telemetry in bursts.)
}

// The camera's socket: a frame that does not come within the timeout, a stream that closes,
// or a header out of range gives an empty image, at once for every later call too.
TEST(SocketCamera, ASilentClosedOrGarbledCameraGivesNoFrameInBoundedTime) {
  testing::TempDir dir;
  for (const char* fault : {"silent", "closes", "garbled", "half"}) {
    const std::string path = dir.File(std::string("camera-") + fault);
    const int listener = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
    ASSERT_EQ(bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    ASSERT_EQ(listen(listener, 1), 0);
    std::atomic<bool> done{false};
    std::thread server([&] {
      const int client = accept(listener, nullptr, nullptr);
      uint8_t request;
      if (read(client, &request, 1) == 1) {
        const std::string f = fault;
        if (f == "garbled") {
          const uint8_t header[8] = {0xFF, 0xFF, 0xFF, 0xFF, 1, 0, 0, 0};  // 65535 x 65535
          (void)!write(client, header, sizeof header);
        } else if (f == "half") {
          const uint8_t header[8] = {4, 0, 2, 0, 1, 0, 0, 0};  // 4 x 2, then 3 of 16 bytes
          (void)!write(client, header, sizeof header);
          (void)!write(client, header, 3);
        }
        if (f == "closes") close(client);
      }
      while (!done) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (std::string(fault) != "closes") close(client);
    });
    DepthCamera camera = SocketCamera(path, 300);
    const auto start = Clock::now();
    const sensor::DepthImage first = camera();
    const auto took = Clock::now() - start;
    EXPECT_TRUE(first.data.empty()) << fault;
    EXPECT_EQ(first.width, 0) << fault;
    EXPECT_LT(took, std::chrono::milliseconds(1000)) << fault;
    const auto again = Clock::now();
    EXPECT_TRUE(camera().data.empty()) << fault;
    EXPECT_LT(Clock::now() - again, std::chrono::milliseconds(50)) << fault;
    done = true;
    server.join();
    close(listener);
  }
}

}  // namespace
}  // namespace planegrip::hw
