#pragma once

#include <deque>
#include <mutex>
#include <random>
#include <vector>

#include "planegrip/controller/controller.hpp"
#include "planegrip/sim/sim_robot.hpp"

namespace planegrip::sim {

/// Faults on the emulated wire, applied to whole frames in both directions.
struct LinkFaults {
  double corrupt_rate = 0.0;  ///< a frame has one byte changed with this probability
  double drop_rate = 0.0;     ///< a frame is lost with this probability
  double latency_ms = 0.0;    ///< every frame arrives this much later
  double cut_after_s = -1.0;  ///< from this time on nothing crosses the wire (< 0: never)
  /// Or this long after the carry began (the base's first velocity command with the arms'
  /// physics running), < 0: never.
  double cut_in_carry_s = -1.0;
  unsigned seed = 1;
};

/// Throws InputError naming the fault when one is out of range.
void ValidateFaults(const LinkFaults& faults);

/// What really happened in an emulated run, for its report (the host never sees it).
struct EmulatorTruth {
  std::vector<Pose2> observed_from;  ///< the true pose at each camera frame
  Pose2 truth_after_move;            ///< the true pose when the last move ended
  Pose2 final_truth;
  PhysicsResult physics;  ///< the judge's verdict on the grip
  struct Trip {
    double time_s = 0.0;              ///< when the watchdog tripped
    double last_valid_frame_s = 0.0;  ///< and the last valid frame before it
  };
  std::vector<Trip> watchdog_trips;
  bool emergency_stopped = false;
  link::FrameCounters controller_frames;  ///< what the controller's decoder saw
  uint64_t frames_dropped_on_wire = 0, frames_corrupted_on_wire = 0;
};

class SimHardware;  // the controller's drivers on the simulated robot (emulator.cpp)

/// The motor controller emulator: the portable controller library (the microcontroller's
/// code) driving the simulated robot (tracked base with slip, MuJoCo arms and object), with
/// faults on the wire. Step() is one control period; a front end calls it in real time with
/// the bytes of a serial line. Thread-safe: Frame() and Truth() may run beside Step().
class Emulator {
 public:
  Emulator(const Scene& scene, const kinematics::RobotModel& model,
           const sensor::PinholeCamera& camera, const TofNoiseConfig& noise, const SlipConfig& slip,
           const PhysicsConfig& physics, const LinkFaults& faults);
  ~Emulator();

  /// One control period at time `now_s`: the host's bytes in (through the wire's faults), the
  /// controller, the physics, and the bytes for the host (through the faults) appended to
  /// `out`.
  void Step(const uint8_t* in, size_t n, double now_s, std::vector<uint8_t>* out);

  /// A depth frame from where the robot truly is.
  sensor::DepthImage Frame();
  EmulatorTruth Truth() const;
  double control_period_s() const;

 private:
  struct Wire {
    std::vector<uint8_t> partial;
    std::deque<std::pair<double, std::vector<uint8_t>>> delayed;
  };
  void Pass(Wire* wire, const uint8_t* bytes, size_t n, double now_s, std::vector<uint8_t>* out);

  mutable std::mutex mutex_;  // the controller and the robot's state
  std::mutex camera_mutex_;   // the camera's rendering (its own noise generator)
  SimRobot robot_;
  std::unique_ptr<SimHardware> hardware_;
  std::unique_ptr<controller::Controller> controller_;
  LinkFaults faults_;
  std::mt19937 rng_;
  Wire to_controller_, to_host_;
  EmulatorTruth truth_;
  uint32_t trips_seen_ = 0;
  double carry_start_s_ = -1.0;
  bool stepped_ = false;
  uint32_t last_ms_ = 0;
};

/// The simulated robot as the firmware's drivers see it in hardware-in-the-loop emulation
/// (docs/firmware.md): the firmware runs the controller; each control period it sends what
/// its drivers are told (ACTUATE), the plant applies it to the simulated robot for one
/// period, and answers what the encoders and current sensors read (SENSE). The drivers are
/// the emulator's (the same joints, base moves with slip, arms' physics). Thread-safe like
/// Emulator.
class Plant {
 public:
  Plant(const Scene& scene, const kinematics::RobotModel& model,
        const sensor::PinholeCamera& camera, const TofNoiseConfig& noise, const SlipConfig& slip,
        const PhysicsConfig& physics);
  ~Plant();
  link::Sense Step(const link::Actuate& actuate, double now_s);
  sensor::DepthImage Frame();
  EmulatorTruth Truth() const;  // without the controller's part (the firmware has it)
  double control_period_s() const;

 private:
  mutable std::mutex mutex_;
  std::mutex camera_mutex_;
  SimRobot robot_;
  std::unique_ptr<SimHardware> hardware_;
  int last_started_ = -1;  // the move id of the last start applied (a repeat is not restarted)
};

}  // namespace planegrip::sim
