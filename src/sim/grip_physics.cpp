#include "planegrip/sim/grip_physics.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>

#include "planegrip/core/error.hpp"

namespace planegrip::sim {
namespace {

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(9);
  s << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}

std::string Quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  std::ostringstream s;
  s.precision(9);
  s << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return s.str();
}

std::string Num(double x) {
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

Eigen::Matrix3d Yaw(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Collision bits: the floor 1, the robot 2, the object both. The robot's parts do not collide
// with each other or the floor, only with the object.
constexpr const char* kFloorBits = R"(contype="1" conaffinity="1")";
constexpr const char* kRobotBits = R"(contype="2" conaffinity="0")";
constexpr const char* kObjectBits = R"(contype="3" conaffinity="3")";

std::string LegBodies(const kinematics::LegModel& leg, const PhysicsConfig& config, size_t index) {
  if (index == leg.chain.size()) return "";
  const kinematics::ChainJoint& c = leg.chain[index];
  std::ostringstream s;
  s << "<body name=\"" << c.name << "\" pos=\"" << Vec(c.origin.translation()) << "\" quat=\""
    << Quat(c.origin.linear()) << "\">";
  if (!c.fixed) {
    double lower = -M_PI, upper = M_PI;
    if (c.actuated >= 0)
      lower = leg.limits[c.actuated].lower_rad, upper = leg.limits[c.actuated].upper_rad;
    s << "<joint name=\"" << c.name << "\" type=\"hinge\" axis=\"" << Vec(c.axis.normalized())
      << "\" range=\"" << Num(lower) << ' ' << Num(upper) << "\" damping=\""
      << Num(config.servo_damping_nms_per_rad) << "\" armature=\"0.002\"/>";
  }
  if (c.child_boxes.empty()) {
    s << R"(<inertial pos="0 0 0" mass="0.005" diaginertia="1e-6 1e-6 1e-6"/>)";
  }
  for (size_t k = 0; k < c.child_boxes.size(); ++k) {
    const kinematics::LinkBox& box = c.child_boxes[k];
    s << "<geom name=\"" << c.name << '_' << k << "\" type=\"box\" size=\"" << Vec(0.5 * box.size_m)
      << "\" pos=\"" << Vec(box.origin.translation()) << "\" quat=\"" << Quat(box.origin.linear())
      << "\" mass=\"" << Num(config.link_mass_kg / static_cast<double>(c.child_boxes.size()))
      << "\" " << kRobotBits << "/>";
    if (c.actuated == 3) {
      // The hand's pad: four spheres in the corners of the box, flush with its face towards
      // the tip. A general convex object (a mesh) touches each in its own point, as a box
      // touches a box in four; with the one contact point MuJoCo finds between a box and a
      // mesh, the object would turn and slide about it.
      const Eigen::Vector3d h = 0.5 * box.size_m;
      const double r = std::min({0.25 * h.y(), 0.25 * h.z(), 0.005});
      for (const double y : {-1.0, 1.0}) {
        for (const double z : {-1.0, 1.0}) {
          const Eigen::Vector3d p(h.x() - r, y * (h.y() - r), z * (h.z() - r));
          s << "<geom name=\"" << c.name << "_pad" << k << (y > 0 ? 'l' : 'r')
            << (z > 0 ? 'u' : 'd') << "\" type=\"sphere\" size=\"" << Num(r) << "\" pos=\""
            << Vec(box.origin * p) << "\" mass=\"0.001\" " << kRobotBits << "/>";
        }
      }
    }
  }
  s << LegBodies(leg, config, index + 1) << "</body>";
  return s.str();
}

// The object's geometry in its frame O (origin on the floor under its centre).
std::string ObjectGeom(const ObjectSpec& object, std::string* assets) {
  // The object's contacts, its own and its feet's: its friction, and priority over the floor's
  // and the hands' (so that the scene's friction is every contact's).
  const std::string contact =
      "friction=\"" + Num(object.friction) + " 0.005 0.0001\" priority=\"1\" condim=\"4\" ";
  std::ostringstream s;
  s << "<geom name=\"object\" ";
  if (object.shape == ObjectShape::kBox) {
    s << "type=\"box\" size=\"" << Vec(0.5 * object.size_m) << "\" pos=\"0 0 "
      << Num(0.5 * object.size_m.z()) << "\"";
  } else {
    ObjectSpec at_origin = object;
    at_origin.X_WO = Pose2();
    std::ostringstream v;
    v.precision(9);
    for (const Eigen::Vector3d& p : ObjectVerticesInWorld(at_origin))
      v << p.x() << ' ' << p.y() << ' ' << p.z() << ' ';
    *assets = "<asset><mesh name=\"object\" vertex=\"" + v.str() + "\"/></asset>";
    s << "type=\"mesh\" mesh=\"object\"";
  }
  s << " mass=\"" << Num(object.mass_kg) << "\" " << contact << kObjectBits << "/>";
  if (object.shape != ObjectShape::kBox) {
    // Feet: a small sphere inside each corner of the base, touching the floor alone (with the
    // object's friction and priority, as the mesh's own contacts). MuJoCo
    // finds few points between a mesh and the floor plane: a prism rested on them sank 1 to
    // 4 mm and crept over the floor by itself (a 1.1 kg octagon 11 mm in 5 s), out from
    // under the grip planned for it; on its corners it stands as a box does.
    ObjectSpec at_origin = object;
    at_origin.X_WO = Pose2();
    std::vector<Eigen::Vector3d> base;
    for (const Eigen::Vector3d& p : ObjectVerticesInWorld(at_origin))
      if (p.z() < 1e-6) base.push_back(p);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : base) centre += p;
    if (!base.empty()) centre /= static_cast<double>(base.size());
    constexpr double kFoot = 0.002;
    for (size_t k = 0; k < base.size(); ++k) {
      Eigen::Vector3d at = base[k];
      const Eigen::Vector3d in = centre - at;
      if (in.norm() > 2.0 * kFoot) at += kFoot * in.normalized();
      at.z() = kFoot;
      s << "<geom name=\"object_foot" << k << "\" type=\"sphere\" size=\"" << Num(kFoot)
        << "\" pos=\"" << Vec(at) << "\" mass=\"0.0001\" " << contact
        << "contype=\"1\" conaffinity=\"0\"/>";
    }
  }
  return s.str();
}

}  // namespace

void ValidateConfig(const PhysicsConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("physics: " + field + " must be " + range);
  };
  if (!(c.timestep_s > 0.0 && c.timestep_s <= 0.005)) fail("timestep_s", "in (0, 0.005]");
  if (!(c.servo_stiffness_nm_per_rad > 0.0 && std::isfinite(c.servo_stiffness_nm_per_rad)))
    fail("servo_stiffness_nm_per_rad", "positive");
  if (!(c.servo_damping_nms_per_rad >= 0.0 && std::isfinite(c.servo_damping_nms_per_rad)))
    fail("servo_damping_nms_per_rad", "non-negative");
  if (!(c.servo_torque_limit_nm > 0.0 && std::isfinite(c.servo_torque_limit_nm)))
    fail("servo_torque_limit_nm", "positive");
  if (!(c.link_mass_kg > 0.0 && c.link_mass_kg <= 10.0)) fail("link_mass_kg", "in (0, 10]");
  if (!(c.control_period_s >= c.timestep_s && c.control_period_s <= 0.1))
    fail("control_period_s", "in [timestep_s, 0.1]");
  if (!(c.clearance_m > 0.0 && c.clearance_m < 0.3)) fail("clearance_m", "in (0, 0.3)");
  if (!(c.slip_m > 0.0 && c.slip_m < 0.3)) fail("slip_m", "in (0, 0.3)");
  if (!(c.max_tilt_rad > 0.0 && c.max_tilt_rad < M_PI / 2)) fail("max_tilt_deg", "in (0, 90)");
  if (!(c.contact_loss_s >= 0.0 && c.contact_loss_s <= 1.0)) fail("contact_loss_s", "in [0, 1]");
  if (!(c.trace_interval_s > 0.0)) fail("trace_interval_s", "positive");
}

std::string BuildGripMjcf(const ObjectSpec& object, const kinematics::RobotModel& robot,
                          const PhysicsConfig& config) {
  std::string assets;
  const std::string object_geom = ObjectGeom(object, &assets);
  std::ostringstream s;
  s << "<mujoco model=\"planegrip_grip\">"
    << "<compiler angle=\"radian\" autolimits=\"true\"/>"
    << "<option timestep=\"" << Num(config.timestep_s)
    << "\" gravity=\"0 0 -9.81\" cone=\"elliptic\" impratio=\"10\" noslip_iterations=\"4\"/>"
    << assets << "<worldbody>"
    << "<geom name=\"floor\" type=\"plane\" size=\"20 20 0.1\" friction=\"0.8 0.005 0.0001\" "
    << kFloorBits << "/>"
    << "<body name=\"object\" pos=\""
    << Vec({object.X_WO.position_m.x(), object.X_WO.position_m.y(), 0.0}) << "\" quat=\""
    << Quat(Yaw(object.X_WO.yaw_rad)) << "\"><freejoint name=\"object\"/>" << object_geom
    << "</body>"
    // The base: a heavy body on two slides and a yaw hinge whose positions and velocities the
    // simulator sets along the path at every step (a kinematic base that still moves what
    // its hands hold by friction, which a teleported mocap body would not).
    << "<body name=\"base\">"
    << "<joint name=\"base_x\" type=\"slide\" axis=\"1 0 0\"/><joint name=\"base_y\" "
       "type=\"slide\" axis=\"0 1 0\"/>"
    << "<joint name=\"base_yaw\" type=\"hinge\" axis=\"0 0 1\"/>"
    << "<inertial pos=\"0 0 0.1\" mass=\"50\" diaginertia=\"2 2 2\"/>"
    << "<geom name=\"body\" type=\"box\" size=\"" << Vec(0.5 * robot.body_size_m) << "\" pos=\""
    << Vec(robot.body_centre_B) << "\" " << kRobotBits << "/>";
  for (const int hand : {robot.left_hand, robot.right_hand})
    s << LegBodies(robot.legs[hand], config, 0);
  s << "</body></worldbody><equality>";
  for (const int hand : {robot.left_hand, robot.right_hand}) {
    const kinematics::LegModel& leg = robot.legs[hand];
    for (const kinematics::ChainJoint& c : leg.chain) {
      if (c.mimic < 0) continue;
      s << "<joint joint1=\"" << c.name << "\" joint2=\"" << leg.joint_names[c.mimic]
        << "\" polycoef=\"" << Num(c.offset) << ' ' << Num(c.multiplier) << " 0 0 0\"/>";
    }
  }
  s << "</equality><actuator>";
  for (const int hand : {robot.left_hand, robot.right_hand}) {
    for (const std::string& joint : robot.legs[hand].joint_names) {
      s << "<position name=\"" << joint << "\" joint=\"" << joint << "\" kp=\""
        << Num(config.servo_stiffness_nm_per_rad) << "\" forcerange=\""
        << Num(-config.servo_torque_limit_nm) << ' ' << Num(config.servo_torque_limit_nm) << "\"/>";
    }
  }
  s << "</actuator></mujoco>";
  return s.str();
}

struct GripPhysics::Impl {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  ObjectSpec object;
  kinematics::RobotModel robot;
  Pose2 X_WB, X_start;                             // where the base is, and where it started
  double forward_m_s = 0.0, yaw_rate_rad_s = 0.0;  // its commanded velocity
  PhysicsConfig config;
  // The judge's state.
  double next_sample = 0.0;
  std::vector<Eigen::Vector3d> vertices_O;  // the object's vertices in its frame
  int object_body = -1, object_geom = -1;
  std::array<int, 3> base_qpos{}, base_dof{};  // x, y, yaw
  struct Hand {
    std::array<int, 4> actuator{};
    std::array<int, 4> qpos{};
    int tip_body = -1;
    std::vector<int> hand_bodies;  // the bodies from the wrist yaw on: the hand
  };
  std::array<Hand, 2> hands;  // left, right
  std::vector<int> robot_dofs;

  ~Impl() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }

  int Id(int type, const std::string& name) const {
    const int id = mj_name2id(model, type, name.c_str());
    if (id < 0) throw std::logic_error("physics: no '" + name + "' in the built model");
    return id;
  }

  void Index() {
    object_body = Id(mjOBJ_BODY, "object");
    object_geom = Id(mjOBJ_GEOM, "object");
    const char* base_joints[3] = {"base_x", "base_y", "base_yaw"};
    for (int k = 0; k < 3; ++k) {
      const int joint = Id(mjOBJ_JOINT, base_joints[k]);
      base_qpos[k] = model->jnt_qposadr[joint];
      base_dof[k] = model->jnt_dofadr[joint];
    }
    ObjectSpec at_origin = object;
    at_origin.X_WO = Pose2();
    vertices_O = ObjectVerticesInWorld(at_origin);
    for (int side = 0; side < 2; ++side) {
      const kinematics::LegModel& leg = robot.legs[side == 0 ? robot.left_hand : robot.right_hand];
      Hand& h = hands[side];
      for (int j = 0; j < 4; ++j) {
        h.actuator[j] = Id(mjOBJ_ACTUATOR, leg.joint_names[j]);
        h.qpos[j] = model->jnt_qposadr[Id(mjOBJ_JOINT, leg.joint_names[j])];
      }
      bool in_hand = false;
      for (const kinematics::ChainJoint& c : leg.chain) {
        if (c.actuated == 3) in_hand = true;
        if (in_hand) h.hand_bodies.push_back(Id(mjOBJ_BODY, c.name));
      }
      h.tip_body = Id(mjOBJ_BODY, leg.chain.back().name);
      for (const kinematics::ChainJoint& c : leg.chain) {
        if (!c.fixed) robot_dofs.push_back(model->jnt_dofadr[Id(mjOBJ_JOINT, c.name)]);
      }
    }
  }

  // Puts the arms at a posture at rest (the mimic joints follow), with the servos holding it.
  void SetPosture(const kinematics::ArmPosture& posture) {
    for (int side = 0; side < 2; ++side) {
      const kinematics::LegModel& leg = robot.legs[side == 0 ? robot.left_hand : robot.right_hand];
      const std::array<double, 4>& q = side == 0 ? posture.left : posture.right;
      for (const kinematics::ChainJoint& c : leg.chain) {
        if (c.fixed) continue;
        const int adr = model->jnt_qposadr[Id(mjOBJ_JOINT, c.name)];
        data->qpos[adr] = kinematics::JointAngle(c, q);
      }
      for (int j = 0; j < 4; ++j) data->ctrl[hands[side].actuator[j]] = q[j];
    }
    mj_forward(model, data);
  }

  void Command(const kinematics::ArmPosture& targets) {
    for (int j = 0; j < 4; ++j) {
      data->ctrl[hands[0].actuator[j]] = targets.left[j];
      data->ctrl[hands[1].actuator[j]] = targets.right[j];
    }
  }

  // Puts the base at X, moving with velocity v (world frame) and turn rate w.
  void SetBase(const Pose2& X, const Eigen::Vector2d& v, double w = 0.0) {
    data->qpos[base_qpos[0]] = X.position_m.x();
    data->qpos[base_qpos[1]] = X.position_m.y();
    data->qpos[base_qpos[2]] = X.yaw_rad;
    data->qvel[base_dof[0]] = v.x();
    data->qvel[base_dof[1]] = v.y();
    data->qvel[base_dof[2]] = w;
  }

  void Step() {
    // Gravity compensation of the arms' own links, from the last step's bias forces.
    for (int dof : robot_dofs) data->qfrc_applied[dof] = data->qfrc_bias[dof];
    mj_step(model, data);
  }

  bool Unstable() const {
    if (data->warning[mjWARN_BADQACC].number > 0 || data->warning[mjWARN_BADQPOS].number > 0 ||
        data->warning[mjWARN_BADQVEL].number > 0) {
      return true;
    }
    for (int i = 0; i < model->nq; ++i) {
      if (!std::isfinite(data->qpos[i])) return true;
    }
    return false;
  }

  Eigen::Vector3d BodyPosition(int body) const {
    return {data->xpos[3 * body], data->xpos[3 * body + 1], data->xpos[3 * body + 2]};
  }

  double Clearance() const {
    const Eigen::Vector3d p = BodyPosition(object_body);
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R(r, c) = data->xmat[9 * object_body + 3 * r + c];
    }
    double lowest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& v : vertices_O) lowest = std::min(lowest, (p + R * v).z());
    return lowest;
  }

  // The angle of the object's vertical axis (its frame's z) from W's.
  double Tilt() const { return std::acos(std::clamp(data->xmat[9 * object_body + 8], -1.0, 1.0)); }

  // The distance of the object's centre of mass from the segment between the two tips.
  double OffHands() const {
    const Eigen::Vector3d c(data->xipos[3 * object_body], data->xipos[3 * object_body + 1],
                            data->xipos[3 * object_body + 2]);
    const Eigen::Vector3d a = BodyPosition(hands[0].tip_body), b = BodyPosition(hands[1].tip_body);
    const Eigen::Vector3d ab = b - a;
    const double t =
        ab.squaredNorm() > 0.0 ? std::clamp((c - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    return (c - (a + t * ab)).norm();
  }

  // The object's centre of mass relative to the midpoint of the tips, and where along the
  // segment between the tips it projects (0 at the left tip, 1 at the right).
  Eigen::Vector3d RelativeToHands(double* along) const {
    const Eigen::Vector3d c(data->xipos[3 * object_body], data->xipos[3 * object_body + 1],
                            data->xipos[3 * object_body + 2]);
    const Eigen::Vector3d a = BodyPosition(hands[0].tip_body), b = BodyPosition(hands[1].tip_body);
    const Eigen::Vector3d ab = b - a;
    *along = ab.squaredNorm() > 0.0 ? (c - a).dot(ab) / ab.squaredNorm() : 0.0;
    return c - 0.5 * (a + b);
  }

  // The normal force of the object's contacts with each hand.
  std::array<double, 2> HandForces() const {
    std::array<double, 2> force{0.0, 0.0};
    for (int i = 0; i < data->ncon; ++i) {
      const mjContact& con = data->contact[i];
      int other = -1;
      if (con.geom1 == object_geom) other = con.geom2;
      if (con.geom2 == object_geom) other = con.geom1;
      if (other < 0) continue;
      const int body = model->geom_bodyid[other];
      for (int side = 0; side < 2; ++side) {
        const auto& bodies = hands[side].hand_bodies;
        if (std::find(bodies.begin(), bodies.end(), body) == bodies.end()) continue;
        mjtNum f[6];
        mj_contactForce(model, data, i, f);
        force[side] += f[0];
      }
    }
    return force;
  }
};

GripPhysics::GripPhysics(const ObjectSpec& object, const kinematics::RobotModel& robot,
                         const Pose2& X_WB, const kinematics::ArmPosture& arms,
                         const PhysicsConfig& config)
    : impl_(std::make_unique<Impl>()) {
  ValidateConfig(config);
  if (robot.left_hand < 0 || robot.right_hand < 0)
    throw InputError("physics: the robot has no hands");
  mjcf_ = BuildGripMjcf(object, robot, config);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "planegrip_grip.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(mjcf_.size())) != 0) {
    throw std::runtime_error("physics: could not make MuJoCo's virtual file");
  }
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], mjcf_.data(), mjcf_.size());
  char error[1024] = "";
  {
    // One model compiled at a time: trials run missions in parallel, and MuJoCo 2.2 does not
    // promise that its XML parser and compiler may run in two threads at once.
    static std::mutex compiling;
    std::lock_guard<std::mutex> lock(compiling);
    impl_->model = mj_loadXML(name, vfs.get(), error, sizeof error);
  }
  mj_deleteVFS(vfs.get());
  if (!impl_->model) throw InputError(std::string("physics: MuJoCo rejected the model: ") + error);
  impl_->data = mj_makeData(impl_->model);
  impl_->object = object;
  impl_->robot = robot;
  impl_->X_WB = X_WB;
  impl_->X_start = X_WB;
  impl_->config = config;
  impl_->Index();
  impl_->SetBase(X_WB, Eigen::Vector2d::Zero());
  impl_->SetPosture(arms);
  judge_ = std::make_unique<HeldJudge>(config, &result_);
}

GripPhysics::~GripPhysics() = default;

void GripPhysics::SetArmTargets(const kinematics::ArmPosture& targets) { impl_->Command(targets); }

void GripPhysics::SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) {
  impl_->forward_m_s = forward_m_s;
  impl_->yaw_rate_rad_s = yaw_rate_rad_s;
}

void GripPhysics::Advance(double duration_s) {
  Impl& sim = *impl_;
  const double dt = sim.config.timestep_s;
  const int steps = std::max(1, static_cast<int>(std::lround(duration_s / dt)));
  for (int i = 0; i < steps && !unstable_; ++i) {
    // The base where its velocity has taken it, moving on at that velocity.
    const Eigen::Vector2d heading(std::cos(sim.X_WB.yaw_rad), std::sin(sim.X_WB.yaw_rad));
    sim.SetBase(sim.X_WB, sim.forward_m_s * heading, sim.yaw_rate_rad_s);
    sim.Step();
    sim.X_WB = {sim.X_WB.position_m + sim.forward_m_s * dt * heading,
                sim.X_WB.yaw_rad + sim.yaw_rate_rad_s * dt};
    if (sim.Unstable()) {
      unstable_ = true;
      judge_->Unstable(sim.data->time);
      break;
    }
    Judge();
  }
  result_.sim_time_s = sim.data->time;
  result_.carried_m = (sim.X_WB.position_m - sim.X_start.position_m).norm();
}

void GripPhysics::Judge() {
  Impl& sim = *impl_;
  HeldObservation o;
  o.t_s = sim.data->time;
  o.clearance_m = sim.Clearance();
  o.force_n = sim.HandForces();
  o.off_hands_m = sim.OffHands();
  o.tilt_rad = sim.Tilt();
  o.offset = sim.RelativeToHands(&o.along);
  o.base_moving = sim.forward_m_s != 0.0 || sim.yaw_rate_rad_s != 0.0;
  if (o.t_s + 1e-12 >= sim.next_sample) {
    sim.next_sample += sim.config.trace_interval_s;
    PhysicsSample s;
    s.t_s = o.t_s;
    s.object_W = {sim.data->xipos[3 * sim.object_body], sim.data->xipos[3 * sim.object_body + 1],
                  sim.data->xipos[3 * sim.object_body + 2]};
    s.tip_left_W = sim.BodyPosition(sim.hands[0].tip_body);
    s.tip_right_W = sim.BodyPosition(sim.hands[1].tip_body);
    s.clearance_m = o.clearance_m;
    s.off_hands_m = o.off_hands_m;
    s.force_left_n = o.force_n[0];
    s.force_right_n = o.force_n[1];
    result_.trace.push_back(s);
  }
  judge_->Observe(o);
}

const PhysicsResult& GripPhysics::result() const {
  judge_->Finish();
  return result_;
}

std::string to_string(HeldFailure failure) {
  switch (failure) {
    case HeldFailure::kNotCarried:
      return "not_carried";
    case HeldFailure::kNotLifted:
      return "not_lifted";
    case HeldFailure::kCameDown:
      return "came_down";
    case HeldFailure::kOutOfHands:
      return "out_of_hands";
    case HeldFailure::kLostTouch:
      return "lost_touch";
    case HeldFailure::kSlid:
      return "slid";
    case HeldFailure::kTilted:
      return "tilted";
    case HeldFailure::kUnstable:
      return "unstable";
    case HeldFailure::kNone:
      return "none";
  }
  return "unknown";
}

namespace {
std::string Millimetres(double m) {
  return std::to_string(static_cast<int>(std::lround(m * 1000.0))) + " mm";
}
std::string Degrees(double rad) {
  return std::to_string(static_cast<int>(std::lround(rad * 180.0 / M_PI))) + " deg";
}
}  // namespace

HeldJudge::HeldJudge(const PhysicsConfig& config, PhysicsResult* result)
    : config_(config), result_(result) {}

void HeldJudge::Fail(HeldFailure failure, double t_s, const std::string& why) {
  result_->held = failure;
  result_->carried = false;
  result_->failure = why;
  result_->failure_time_s = t_s;
}

void HeldJudge::Unstable(double t_s) {
  if (result_->held == HeldFailure::kUnstable) return;
  Fail(HeldFailure::kUnstable, t_s, "the physics became unstable");
}

void HeldJudge::Observe(const HeldObservation& o) {
  PhysicsResult& r = *result_;
  if (r.held == HeldFailure::kUnstable) return;
  // Contact points come and go from step to step; a hand that stays off for a while has let go.
  // Counted in whole steps, so that 50 steps of 1 ms are exactly the 50 ms allowed.
  const long allowed = std::lround(config_.contact_loss_s / config_.timestep_s);
  for (int side = 0; side < 2; ++side) {
    untouched_steps_[side] = o.force_n[side] > 0.0 ? 0 : untouched_steps_[side] + 1;
  }
  const bool touching = untouched_steps_[0] <= allowed && untouched_steps_[1] <= allowed;
  const bool between = o.along > 0.0 && o.along < 1.0;
  const bool clear = o.clearance_m >= config_.clearance_m;
  const bool upright = o.tilt_rad <= config_.max_tilt_rad;
  if (clear && touching && between) r.lifted = true;
  if (!r.carry_started) {
    r.clearance_after_lift_m = std::max(r.clearance_after_lift_m, o.clearance_m);
    if (!o.base_moving) return;
    // The carry begins: from here on the object must stay held.
    r.carry_started = true;
    r.clearance_after_lift_m = o.clearance_m;
    r.min_clearance_carry_m = o.clearance_m;
    r.max_off_hands_m = o.off_hands_m;
    r.max_tilt_rad = o.tilt_rad;
    r.squeeze_force_left_n = o.force_n[0];
    r.squeeze_force_right_n = o.force_n[1];
    grip_offset_ = o.offset;
    if (clear && touching && between && upright) {
      r.held = HeldFailure::kNone;
      r.carried = true;
      r.failure.clear();
    } else {
      Fail(HeldFailure::kNotLifted, o.t_s,
           "the object was not lifted when the carry began: its lowest point is " +
               Millimetres(o.clearance_m) + " above the floor, it leans " + Degrees(o.tilt_rad) +
               " (held means at least " + Millimetres(config_.clearance_m) +
               ", between and touching both hands, within " + Degrees(config_.max_tilt_rad) +
               " of upright)");
    }
    return;
  }
  if (r.held != HeldFailure::kNone) return;
  const double slip = (o.offset - grip_offset_).norm();
  r.min_clearance_carry_m = std::min(r.min_clearance_carry_m, o.clearance_m);
  r.max_off_hands_m = std::max(r.max_off_hands_m, o.off_hands_m);
  r.max_slip_m = std::max(r.max_slip_m, slip);
  r.max_tilt_rad = std::max(r.max_tilt_rad, o.tilt_rad);
  if (!clear) {
    Fail(HeldFailure::kCameDown, o.t_s,
         "the object slipped: its lowest point came down to " + Millimetres(o.clearance_m) +
             " above the floor (held means at least " + Millimetres(config_.clearance_m) + ")");
  } else if (!between) {
    Fail(HeldFailure::kOutOfHands, o.t_s, "the object slipped out from between the hands");
  } else if (!touching) {
    Fail(HeldFailure::kLostTouch, o.t_s,
         std::string("the object slipped: it lost touch with the ") +
             (untouched_steps_[0] > allowed ? "left" : "right") + " hand");
  } else if (slip > config_.slip_m) {
    Fail(HeldFailure::kSlid, o.t_s,
         "the object slipped: it moved " + Millimetres(slip) +
             " in the hands (held means less than " + Millimetres(config_.slip_m) + ")");
  } else if (!upright) {
    Fail(HeldFailure::kTilted, o.t_s,
         "the object tipped in the hands: it leans " + Degrees(o.tilt_rad) +
             " (held means within " + Degrees(config_.max_tilt_rad) + " of upright)");
  }
}

void HeldJudge::Finish() const {
  PhysicsResult& r = *result_;
  if (r.carry_started || r.held == HeldFailure::kUnstable) return;
  r.failure = r.lifted ? "the object was lifted but never carried"
                       : "the object was not lifted: its lowest point rose to " +
                             Millimetres(r.clearance_after_lift_m) +
                             " above the floor (held means at least " +
                             Millimetres(config_.clearance_m) + ")";
}

robot::ArmState GripPhysics::ReadArms() const {
  const Impl& sim = *impl_;
  robot::ArmState state;
  for (int j = 0; j < 4; ++j) {
    state.position_rad.left[j] = sim.data->qpos[sim.hands[0].qpos[j]];
    state.position_rad.right[j] = sim.data->qpos[sim.hands[1].qpos[j]];
    state.effort_nm.left[j] = sim.data->actuator_force[sim.hands[0].actuator[j]];
    state.effort_nm.right[j] = sim.data->actuator_force[sim.hands[1].actuator[j]];
  }
  return state;
}

Pose2 GripPhysics::BasePose() const { return impl_->X_WB; }

}  // namespace planegrip::sim
