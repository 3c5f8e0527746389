// Our forward kinematics against KDL's, both built from the same URDF: KDL is an independent
// implementation of the chain product (segments, joint axes, frames).
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <random>
#include <sstream>

#include "planegrip/io/robot_loader.hpp"
#include "planegrip/kinematics/leg_ik.hpp"

namespace planegrip::kinematics {
namespace {

const std::string kUrdf =
    std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf";

KDL::Frame ToKdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

// A KDL chain from base_link to `tip`, and for each of its joints the URDF joint.
KDL::Chain KdlChain(const urdf::ModelInterface& model, const std::string& tip,
                    std::vector<urdf::JointConstSharedPtr>* movable) {
  std::vector<urdf::JointConstSharedPtr> joints;
  for (auto link = model.getLink(tip); link && link->parent_joint;
       link = model.getLink(link->parent_joint->parent_link_name)) {
    joints.insert(joints.begin(), link->parent_joint);
  }
  KDL::Chain chain;
  for (const auto& j : joints) {
    const KDL::Frame origin = ToKdl(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), origin));
    } else {
      const KDL::Vector axis = origin.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z);
      chain.addSegment(
          KDL::Segment(KDL::Joint(j->name, origin.p, axis, KDL::Joint::RotAxis), origin));
      movable->push_back(j);
    }
  }
  return chain;
}

// KDL's joint values for actuated angles q: actuated joints by name, mimic joints from
// their source.
KDL::JntArray KdlValues(const LegModel& leg, const std::vector<urdf::JointConstSharedPtr>& movable,
                        const std::array<double, 4>& q) {
  KDL::JntArray values(movable.size());
  for (size_t i = 0; i < movable.size(); ++i) {
    const auto& j = movable[i];
    const std::string source = j->mimic ? j->mimic->joint_name : j->name;
    const size_t index =
        static_cast<size_t>(std::find(leg.joint_names.begin(), leg.joint_names.end(), source) -
                            leg.joint_names.begin());
    EXPECT_LT(index, 4u) << source;
    values(i) = j->mimic ? j->mimic->multiplier * q[index] + j->mimic->offset : q[index];
  }
  return values;
}

TEST(KdlCrossCheck, ForwardKinematicsAgreeAndIkTargetsAreReachedInKdl) {
  std::ifstream in(kUrdf);
  std::stringstream text;
  text << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  ASSERT_TRUE(model);
  const RobotModel robot = io::LoadRobotModel(kUrdf);
  std::mt19937 rng(5);
  for (const LegModel& leg : robot.legs) {
    std::vector<urdf::JointConstSharedPtr> movable;
    const KDL::Chain chain = KdlChain(*model, leg.tip_link, &movable);
    KDL::ChainFkSolverPos_recursive fk(chain);
    for (int trial = 0; trial < 500; ++trial) {
      std::array<double, 4> q;
      for (int j = 0; j < 4; ++j) {
        q[j] = std::uniform_real_distribution<double>(leg.limits[j].lower_rad,
                                                      leg.limits[j].upper_rad)(rng);
      }
      KDL::JntArray values = KdlValues(leg, movable, q);
      KDL::Frame tip;
      ASSERT_GE(fk.JntToCart(values, tip), 0);
      const Eigen::Isometry3d ours = ForwardKinematics(leg, q);
      EXPECT_LT((ours.translation() - Eigen::Vector3d(tip.p.x(), tip.p.y(), tip.p.z())).norm(),
                1e-12);
      // And the closed-form IK of that target, run through KDL, lands on it.
      const Eigen::Vector3d x = ours.linear().col(0);
      const LegIkResult ik = SolveLegIk(leg, ours.translation(), std::atan2(x.y(), x.x()));
      ASSERT_EQ(ik.status, IkStatus::kOk);
      values = KdlValues(leg, movable, ik.solutions[ik.best].q);
      ASSERT_GE(fk.JntToCart(values, tip), 0);
      EXPECT_LT((Eigen::Vector3d(tip.p.x(), tip.p.y(), tip.p.z()) - ours.translation()).norm(),
                1e-9);
    }
  }
}

}  // namespace
}  // namespace planegrip::kinematics
