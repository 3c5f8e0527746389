// Hardware in the loop, in one process: the firmware's controller and its plant drivers
// (firmware/plant_drivers.hpp) against the simulator's plant, over the plant link's frames,
// one ACTUATE and one SENSE per cycle, as in QEMU. A move's odometry arrives with its end.
#include <gtest/gtest.h>

#include <vector>

#include "../../firmware/plant_drivers.hpp"
#include "planegrip/controller/controller.hpp"
#include "planegrip/sim/emulator.hpp"
#include "support/paper_setup.hpp"

namespace planegrip::sim {
namespace {

std::vector<uint8_t> g_to_plant;
bool ToPlant(const uint8_t* data, size_t n) {
  g_to_plant.insert(g_to_plant.end(), data, data + n);
  return true;
}

TEST(Plant, AMoveThroughThePlantDriversEndsWithItsOdometry) {
  const testing::PaperSetup paper;
  const io::SceneSettings& s = paper.settings;
  Plant plant(s.scene, paper.model, paper.sensor.camera, s.noise, s.slip, s.physics);
  firmware::PlantDrivers drivers(ToPlant);
  controller::Controller controller(&drivers, controller::DefaultControllerConfig());
  link::FrameDecoder from_controller(link::BodyLength), at_plant(link::PlantBodyLength);
  uint8_t seq = 0, plant_seq = 0;
  link::Telemetry telemetry;
  uint32_t now_ms = 0;
  const auto send = [&](link::MessageType type, const uint8_t* body, size_t n) {
    uint8_t frame[link::kMaxEncoded];
    const size_t length =
        link::EncodeFrame(static_cast<uint8_t>(type), seq++, body, n, frame, sizeof frame);
    controller.Receive(frame, length, now_ms);
  };
  link::Setpoint setpoint;  // the host's heartbeat: the arms stowed, the tracks still
  const kinematics::ArmPosture stowed = kinematics::StowedPosture();
  for (int k = 0; k < link::kJoints; ++k) {
    setpoint.joint_target[k] = static_cast<int16_t>(std::lround(stowed.left[k % 4] * 1e4));
  }
  const auto cycle = [&] {
    now_ms += 10;
    uint8_t heartbeat[link::kMaxBody];
    send(link::MessageType::kSetpoint, heartbeat, link::Encode(setpoint, heartbeat));
    controller.Tick(now_ms);
    g_to_plant.clear();
    drivers.Cycle();
    link::Frame f;
    for (uint8_t b : g_to_plant) {  // the plant answers each ACTUATE
      link::Actuate a;
      if (!at_plant.Push(b, &f) || !link::Decode(f.body, f.body_length, &a)) continue;
      const link::Sense sense = plant.Step(a, now_ms * 1e-3);
      uint8_t body[link::kMaxBody], frame[link::kMaxEncoded];
      const size_t length =
          link::EncodeFrame(static_cast<uint8_t>(link::PlantType::kSense), plant_seq++, body,
                            link::Encode(sense, body), frame, sizeof frame);
      drivers.Receive(frame, length);  // arrives for the next cycle
    }
    controller.QueueTelemetry(now_ms);
    uint8_t out[1024];
    for (size_t n; (n = controller.Transmit(out, sizeof out)) > 0;) {
      for (size_t i = 0; i < n; ++i) {
        if (from_controller.Push(out[i], &f) &&
            f.type == static_cast<uint8_t>(link::MessageType::kTelemetry)) {
          link::Decode(f.body, f.body_length, &telemetry);
        }
      }
    }
  };
  uint8_t body[link::kMaxBody];
  send(link::MessageType::kHello, body, link::Encode(link::Hello{}, body));
  cycle();
  send(link::MessageType::kArm, body, 0);
  for (int i = 0; i < 5; ++i) cycle();
  link::Move m;
  m.move_id = 1, m.first_turn_urad = 785398, m.distance_um = 300000, m.speed_mm_s = 200,
  m.turn_mrad_s = 500;
  send(link::MessageType::kMove, body, link::Encode(m, body));
  int cycles = 0;
  bool moving_seen = false;
  for (; cycles < 1000; ++cycles) {
    cycle();
    moving_seen = moving_seen || (telemetry.flags & link::kMoving);
    if (telemetry.move_done == 1 && !(telemetry.flags & link::kMoving)) break;
  }
  EXPECT_TRUE(moving_seen);
  // pi/4 at 0.5 rad/s and 0.3 m at 0.2 m/s: about 3.07 s.
  EXPECT_NEAR(cycles, 307, 10);
  EXPECT_NEAR(telemetry.x_um * 1e-6, 0.3 * std::cos(M_PI / 4), 0.01);
  EXPECT_NEAR(telemetry.y_um * 1e-6, 0.3 * std::sin(M_PI / 4), 0.01);
  EXPECT_NEAR(telemetry.yaw_urad * 1e-6, M_PI / 4, 0.01);
}

}  // namespace
}  // namespace planegrip::sim
