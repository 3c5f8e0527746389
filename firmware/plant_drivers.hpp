#pragma once

// The controller's drivers answered by the simulator over the plant link (docs/firmware.md):
// hardware in the loop, in emulation. Each control cycle Cycle() sends one ACTUATE (the
// joint targets, the tracks' velocity, a move started or stopped) and the latest SENSE the
// plant answered is what the encoders and current sensors read. Portable: no heap.

#include <cstddef>
#include <cstdint>

#include "planegrip/controller/controller.hpp"
#include "planegrip/link/frame.hpp"
#include "planegrip/link/messages.hpp"

namespace planegrip::firmware {

class PlantDrivers final : public controller::Hardware {
 public:
  /// `write` sends bytes to the plant (false when they did not fit: the cycle's ACTUATE is
  /// lost, the next one carries the same targets).
  using Write = bool (*)(const uint8_t* data, size_t n);
  explicit PlantDrivers(Write write) : write_(write), decoder_(link::PlantBodyLength) {}

  void SetJointTargets(const int16_t target[link::kJoints]) override {
    for (int j = 0; j < link::kJoints; ++j) actuate_.joint_target[j] = target[j];
  }
  void SetBaseVelocity(int16_t forward_mm_s, int16_t yaw_mrad_s) override {
    actuate_.forward_mm_s = forward_mm_s;
    actuate_.yaw_mrad_s = yaw_mrad_s;
  }
  // A start or stop is sent in every ACTUATE until a SENSE shows the plant applied one that
  // carried it (an ACTUATE can be lost: a full ring, a line's error); the plant applies a
  // repeated start of the same move once.
  void StartMove(const link::Move& move) override {
    op_ = link::MoveOp::kStart;
    actuate_.move = move;
    move_pending_ = true;  // active until a SENSE that saw this start says otherwise
    start_sent_ = false;
  }
  bool MoveActive() override { return move_pending_ || sense_.move_active != 0; }
  void StopMove() override {
    op_ = link::MoveOp::kStop;
    start_sent_ = false;
    move_pending_ = false;
    sense_.move_active = 0;
  }
  void ReadJoints(int16_t position[link::kJoints], int16_t effort[link::kJoints]) override {
    for (int j = 0; j < link::kJoints; ++j) {
      position[j] = have_sense_ ? sense_.joint_position[j] : actuate_.joint_target[j];
      effort[j] = sense_.joint_effort[j];
    }
  }
  void ReadOdometry(int32_t* x_um, int32_t* y_um, int32_t* yaw_urad) override {
    *x_um = sense_.x_um, *y_um = sense_.y_um, *yaw_urad = sense_.yaw_urad;
  }

  /// Bytes from the plant (any amount, as they arrive).
  void Receive(const uint8_t* data, size_t n) {
    link::Frame f;
    for (size_t i = 0; i < n; ++i) {
      if (!decoder_.Push(data[i], &f)) continue;
      link::Sense s;
      if (f.type != static_cast<uint8_t>(link::PlantType::kSense) ||
          !link::Decode(f.body, f.body_length, &s)) {
        continue;
      }
      // A start is seen once the plant has applied the ACTUATE that carried it.
      if (start_sent_ && static_cast<int16_t>(s.actuate_id - start_id_) >= 0) {
        move_pending_ = false;  // the plant has applied the op: its SENSE says the rest
        op_ = link::MoveOp::kNone;
        start_sent_ = false;
      }
      sense_ = s;
      have_sense_ = true;
      ++senses_;
    }
  }
  /// Once per control cycle: this cycle's ACTUATE to the plant.
  void Cycle() {
    actuate_.id = ++id_;
    actuate_.move_op = op_;
    if (op_ != link::MoveOp::kNone && !start_sent_) start_id_ = actuate_.id, start_sent_ = true;
    uint8_t body[link::kMaxBody];
    uint8_t frame[link::kMaxEncoded];
    const size_t n = link::Encode(actuate_, body);
    const size_t length = link::EncodeFrame(static_cast<uint8_t>(link::PlantType::kActuate), seq_++,
                                            body, n, frame, sizeof frame);
    write_(frame, length);
  }
  uint32_t senses() const { return senses_; }

 private:
  Write write_;
  link::FrameDecoder decoder_;
  link::Actuate actuate_;
  link::MoveOp op_ = link::MoveOp::kNone;  // the start or stop not yet seen applied
  link::Sense sense_;
  bool have_sense_ = false, move_pending_ = false, start_sent_ = false;
  uint16_t id_ = 0, start_id_ = 0;
  uint8_t seq_ = 0;
  uint32_t senses_ = 0;
};

}  // namespace planegrip::firmware
