#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "planegrip/hw/serial.hpp"
#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/link/frame.hpp"
#include "planegrip/link/messages.hpp"
#include "planegrip/robot/robot.hpp"

namespace planegrip::hw {

/// Settings of the host's end of the link (docs/protocol.md).
struct LinkConfig {
  double control_period_s = 0.01;  ///< a SETPOINT every period
  int loss_timeout_ms = 250;       ///< no valid TELEMETRY this long: the link is lost
  int retry_ms = 50;               ///< an unacknowledged command is sent again after this
  int retries = 10;                ///< and given up (the link lost) after this many
  double move_speed_m_s = robot::BaseSpeeds{}.forward_m_s;  ///< MOVE's driving speed
  double turn_rate_rad_s = robot::BaseSpeeds{}.turn_rad_s;  ///< and turning speed
  // What telemetry can plausibly say (docs/protocol.md, "What the host believes"): beyond
  // it, the telemetry is a link fault, the robot is stopped and the link given up.
  double plausible_speed_m_s = 1.0;          ///< odometry's step over the controller's clock
  double plausible_yaw_rate_rad_s = 3.0;     ///< and its yaw's
  double plausible_effort_nm = 25.0;         ///< the URDF's 20 N m and a margin
  double plausible_joint_margin_rad = 0.05;  ///< beyond the URDF's joint limits
  /// The controller's clock between two telemetry frames: it advances, by at most this.
  int plausible_clock_step_ms = 1000;
};

/// What went over the link, for the report.
struct LinkCounters {
  uint32_t setpoints_sent = 0;
  uint32_t telemetry_received = 0;
  uint32_t commands_retried = 0;
  uint32_t frames_dropped = 0;             ///< by the host's decoder (corrupt, cut short)
  uint32_t controller_frames_dropped = 0;  ///< by the controller's, from its telemetry
  uint32_t watchdog_trips = 0;             ///< the controller's, from its telemetry
};

/// The link as the operator watches it (the console's robot panel).
struct LinkHealth {
  double telemetry_age_ms = -1.0;  ///< since the last TELEMETRY believed; -1 before any
  LinkCounters counters;
  bool armed = false, stopped = false, watchdog_tripped = false, moving = false;
  bool lost = false;               ///< the host has given the link up (message() says why)
  uint16_t controller_errors = 0;  ///< the controller's error_count
};

/// A depth camera as the host sees it: one frame per call (empty when none came).
using DepthCamera = std::function<sensor::DepthImage()>;

/// The controller emulator's camera channel (docs/protocol.md, "Depth frames"): a Unix
/// socket at `path`. Throws InputError naming it when it cannot connect. A frame that does
/// not arrive whole within `timeout_ms`, a closed socket or a header out of range gives an
/// empty image, and so does every call after it (the stream is out of step).
DepthCamera SocketCamera(const std::string& path, int timeout_ms = 2000);

/// The real robot, or the controller emulator, through the serial link: the host's end of
/// the protocol as a robot::Robot. Each Cycle() sends the latest joint targets and base
/// velocity as a SETPOINT and waits for the next TELEMETRY; an I/O thread keeps the
/// heartbeat (a SETPOINT in every control period the mission sends none), reads
/// TELEMETRY and acknowledgements, resends unacknowledged commands, and notices a lost link.
class LinkRobot : public robot::Robot {
 public:
  LinkRobot(std::unique_ptr<BytePort> port, DepthCamera camera, const kinematics::RobotModel& model,
            const LinkConfig& config = {});
  ~LinkRobot() override;

  /// The handshake: HELLO (versions must agree), then ARM. False, with the reason in
  /// StopReason() and message(), when the controller does not answer or disagrees.
  bool Connect();

  sensor::DepthImage Observe() override;
  Pose2 MoveTo(const Pose2& target) override;
  Pose2 Odometry() const override;
  void SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) override;
  bool SetArmTargets(const kinematics::ArmPosture& targets) override;
  robot::ArmState ReadArms() const override;
  double ControlPeriod() const override { return config_.control_period_s; }
  bool Cycle() override;
  void EmergencyStop() override;
  robot::RobotStop StopReason() const override;
  std::string StopMessage() const override;

  const std::string& message() const { return message_; }
  LinkCounters counters() const;
  /// Any thread, at any time.
  LinkHealth Health() const;

 private:
  void Run();
  void SendSetpoint();
  void SendFrame(link::MessageType type, uint8_t seq, const uint8_t* body, size_t n);
  // Sends an acknowledged command and waits for its ACK (or HELLO_ACK); false when lost.
  bool Command(link::MessageType type, const uint8_t* body, size_t n, link::AckResult* result);
  void Lose(const std::string& why);
  // Empty when `t` is what the robot could report after `previous`, else why not.
  std::string Implausible(const link::Telemetry& t) const;

  std::unique_ptr<BytePort> port_;
  DepthCamera camera_;
  kinematics::RobotModel model_;
  LinkConfig config_;
  std::array<int, 2> hand_first_joint_{0, 4};  // the hands' first joint in the protocol's order

  std::mutex write_mutex_;  // one frame at a time on the wire
  mutable std::mutex mutex_;
  std::condition_variable telemetry_arrived_;
  link::Setpoint setpoint_;       // what the I/O thread sends
  link::Telemetry telemetry_;     // the latest
  uint64_t telemetry_count_ = 0;  // how many arrived
  uint64_t consumed_ = 0;         // the last one a Cycle() waited for
  std::chrono::steady_clock::time_point last_telemetry_, last_setpoint_;
  bool have_telemetry_ = false;
  // Telemetry is believed (and checked) only after the controller's HELLO_ACK: what came
  // before may be frames a serial line or pty buffered while no host read (docs/protocol.md,
  // "Telemetry before HELLO"), seconds old.
  bool hello_acked_ = false;
  // The command in flight.
  bool pending_ = false, answered_ = false;
  uint8_t pending_type_ = 0, pending_seq_ = 0;
  link::AckResult answer_ = link::AckResult::kOk;
  link::HelloAck hello_ack_;
  // The streamed frames' counter (SETPOINT) and the acknowledged commands' own (HELLO, ARM,
  // STOP, MOVE): +1 for each new command, so that the next never repeats the last one's seq.
  uint8_t seq_ = 0, command_seq_ = 0, move_id_ = 0;
  std::array<kinematics::JointLimits, link::kJoints> joint_limits_{};
  std::atomic<bool> quit_{false};
  bool lost_ = false, stopped_ = false, connected_ = false;
  std::string message_;
  LinkCounters counters_;
  link::FrameDecoder decoder_{link::BodyLength};
  std::thread io_;
};

}  // namespace planegrip::hw
