#include "planegrip/io/robot_loader.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The transform from base_link to `link` through fixed and zero-angle joints.
Eigen::Isometry3d ChainTransform(const urdf::ModelInterface& model, const std::string& link) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  urdf::LinkConstSharedPtr current = model.getLink(link);
  while (current && current->parent_joint) {
    X = ToIsometry(current->parent_joint->parent_to_joint_origin_transform) * X;
    current = model.getLink(current->parent_joint->parent_link_name);
  }
  return X;
}

// The boxes among a link's collision geometries (other shapes are left out).
std::vector<kinematics::LinkBox> CollisionBoxes(const urdf::Link& link) {
  std::vector<kinematics::LinkBox> boxes;
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry || collision->geometry->type != urdf::Geometry::BOX) {
      continue;
    }
    const auto* box = static_cast<const urdf::Box*>(collision->geometry.get());
    boxes.push_back({{box->dim.x, box->dim.y, box->dim.z}, ToIsometry(collision->origin)});
  }
  return boxes;
}

kinematics::LegModel LoadLeg(const std::string& path, const urdf::ModelInterface& model,
                             const std::string& tip, bool has_hand) {
  const std::string suffix = has_hand ? "_hand_tip" : "_foot";
  kinematics::LegModel leg;
  leg.name = tip.substr(0, tip.size() - suffix.size());
  leg.has_hand = has_hand;
  leg.tip_link = tip;
  const auto fail = [&](const std::string& what) -> kinematics::LegModel {
    throw InputError(path + ": leg '" + leg.name + "': " + what);
  };
  // Walk from the tip up to base_link.
  std::vector<urdf::JointConstSharedPtr> joints;
  urdf::LinkConstSharedPtr link = model.getLink(tip);
  while (link && link->parent_joint) {
    joints.push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  if (!link || link->name != "base_link") return fail("its tip is not connected to base_link");
  std::reverse(joints.begin(), joints.end());
  std::vector<std::string> actuated;
  for (const auto& j : joints) {
    kinematics::ChainJoint c;
    c.name = j->name;
    c.origin = ToIsometry(j->parent_to_joint_origin_transform);
    if (const urdf::LinkConstSharedPtr child = model.getLink(j->child_link_name)) {
      c.child_boxes = CollisionBoxes(*child);
    }
    if (j->type == urdf::Joint::FIXED) {
      leg.chain.push_back(c);
      continue;
    }
    if (j->type != urdf::Joint::REVOLUTE) {
      return fail("joint '" + j->name + "' must be revolute or fixed");
    }
    c.fixed = false;
    c.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    if (!(c.axis.norm() > 0.0)) return fail("joint '" + j->name + "' has no axis");
    if (j->mimic) {
      const auto source = std::find(actuated.begin(), actuated.end(), j->mimic->joint_name);
      if (source == actuated.end()) {
        return fail("joint '" + j->name + "' mimics '" + j->mimic->joint_name +
                    "', which is not an earlier joint of the leg");
      }
      c.mimic = static_cast<int>(source - actuated.begin());
      c.multiplier = j->mimic->multiplier;
      c.offset = j->mimic->offset;
    } else {
      if (actuated.size() >= 4) return fail("has more than four actuated joints");
      c.actuated = static_cast<int>(actuated.size());
      if (!j->limits) return fail("joint '" + j->name + "' has no limits");
      leg.limits[c.actuated] = {j->limits->lower, j->limits->upper};
      leg.joint_names[c.actuated] = j->name;
      actuated.push_back(j->name);
    }
    leg.chain.push_back(c);
  }
  if (actuated.size() != 4) {
    return fail("has " + std::to_string(actuated.size()) +
                " actuated joints; planegrip's legs have four (hip yaw, shoulder pitch, elbow "
                "pitch, wrist yaw)");
  }
  // The closed-form model: read the geometry off the chain and check its form.
  const auto joint_of = [&](int index) -> const kinematics::ChainJoint& {
    for (const auto& c : leg.chain) {
      if (c.actuated == index) return c;
    }
    throw InputError(path + ": leg '" + leg.name + "': missing joint");
  };
  const auto vertical = [](const Eigen::Vector3d& axis) {
    return std::abs(std::abs(axis.normalized().z()) - 1.0) < 1e-6;
  };
  const auto pitch = [](const Eigen::Vector3d& axis) {
    return std::abs(std::abs(axis.normalized().y()) - 1.0) < 1e-6;
  };
  if (!vertical(joint_of(0).axis)) return fail("the first joint must be a hip yaw about Z");
  if (!pitch(joint_of(1).axis) || !pitch(joint_of(2).axis)) {
    return fail("the second and third joints must pitch about the leg's Y axis");
  }
  if (joint_of(1).axis.normalized().y() > 0.0 || joint_of(2).axis.normalized().y() > 0.0) {
    return fail("the pitch joints must turn about -Y (positive angles lift the leg)");
  }
  if (!vertical(joint_of(3).axis)) return fail("the fourth joint must be a wrist yaw about Z");
  if (joint_of(1).origin.translation().norm() > 1e-9) {
    return fail("the shoulder pitch joint must sit on the hip yaw axis (zero offset)");
  }
  // Check the levelling and measure the links with the forward kinematics at known angles.
  const auto tip_at = [&](const std::array<double, 4>& q) {
    return kinematics::ForwardKinematics(leg, q);
  };
  const Eigen::Isometry3d zero = tip_at({0, 0, 0, 0});
  const Eigen::Isometry3d bent = tip_at({0, 0.7, -1.1, 0});
  if (!zero.linear().isApprox(bent.linear(), 1e-9)) {
    return fail("the wrist is not kept level (mimic joints must undo the shoulder and elbow)");
  }
  // The hip: where the yaw joint's frame is.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (const auto& c : leg.chain) {
    X = X * c.origin;
    if (c.actuated == 0) break;
  }
  leg.p_BH = X.translation();
  // Lengths: from the tip positions of three poses of the arm.
  const Eigen::Vector3d tip0 = zero.translation();
  const Eigen::Vector3d raised = tip_at({0, M_PI / 2, 0, 0}).translation();  // arm straight up
  const Eigen::Vector3d elbow_up = tip_at({0, 0, M_PI / 2, 0}).translation();
  const double reach = (raised - leg.p_BH).head<2>().norm();  // hand only, arm vertical
  leg.hand_m = reach;
  leg.upper_arm_m = (elbow_up - leg.p_BH).head<2>().norm() - leg.hand_m;
  leg.forearm_m = (tip0 - leg.p_BH).head<2>().norm() - leg.hand_m - leg.upper_arm_m;
  if (!(leg.upper_arm_m > 1e-4 && leg.forearm_m > 1e-4 && leg.hand_m >= 0.0) ||
      std::abs(tip0.z() - leg.p_BH.z()) > 1e-9) {
    return fail("link lengths must be positive and the arm must lie along the hip's X axis");
  }
  return leg;
}

// What urdfdom lets through: a link that is the child of two joints (the model keeps one of
// them), joint limits upside down or not finite, boxes of no or negative size, negative or
// non-finite masses. Each named, with the joint or link.
void CheckTreeAndValues(const std::string& path, const urdf::ModelInterface& model) {
  std::map<std::string, std::string> parent_joint;  // child link: the joint that holds it
  for (const auto& [name, joint] : model.joints_) {
    const auto [at, inserted] = parent_joint.emplace(joint->child_link_name, name);
    if (!inserted) {
      throw InputError(path + ": link '" + joint->child_link_name + "' has two parents (joints '" +
                       at->second + "' and '" + name + "'): a URDF must be a tree");
    }
    const auto finite = [](double v) { return std::isfinite(v); };
    const urdf::Pose& o = joint->parent_to_joint_origin_transform;
    if (!(finite(o.position.x) && finite(o.position.y) && finite(o.position.z) &&
          finite(o.rotation.x) && finite(o.rotation.y) && finite(o.rotation.z) &&
          finite(o.rotation.w))) {
      throw InputError(path + ": joint '" + name + "': origin must be finite");
    }
    if (joint->limits &&
        (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::PRISMATIC)) {
      const urdf::JointLimits& l = *joint->limits;
      if (!(finite(l.lower) && finite(l.upper) && l.lower < l.upper)) {
        throw InputError(path + ": joint '" + name + "': limit lower " + std::to_string(l.lower) +
                         " must be below upper " + std::to_string(l.upper) + " (both finite)");
      }
      if (!(finite(l.effort) && l.effort > 0.0 && finite(l.velocity) && l.velocity > 0.0)) {
        throw InputError(path + ": joint '" + name + "': effort and velocity limits must be " +
                         "positive and finite");
      }
    }
  }
  // urdfdom finds the one root but not a loop that hangs off no root: links that are each
  // other's parents (every walk up the tree must end, or the chain walks below never would).
  // Each link is walked over once: a walk stops at a link an earlier walk finished.
  std::set<std::string> ends_at_root;
  for (const auto& [start, unused] : parent_joint) {
    std::set<std::string> path_up;
    std::string link = start;
    while (parent_joint.count(link) != 0 && ends_at_root.count(link) == 0) {
      if (!path_up.insert(link).second) {
        throw InputError(path + ": link '" + link + "' is its own ancestor (joint '" +
                         parent_joint.at(link) + "' closes a loop): a URDF must be a tree");
      }
      link = model.joints_.at(parent_joint.at(link))->parent_link_name;
    }
    ends_at_root.insert(path_up.begin(), path_up.end());
  }
  for (const auto& [name, link] : model.links_) {
    if (link->inertial && !(std::isfinite(link->inertial->mass) && link->inertial->mass >= 0.0)) {
      throw InputError(path + ": link '" + name + "': mass must be finite and >= 0");
    }
    for (const auto& collision : link->collision_array) {
      if (!collision || !collision->geometry || collision->geometry->type != urdf::Geometry::BOX) {
        continue;
      }
      const urdf::Vector3& d = static_cast<const urdf::Box*>(collision->geometry.get())->dim;
      if (!(d.x > 0.0 && d.y > 0.0 && d.z > 0.0 && d.x < 100.0 && d.y < 100.0 && d.z < 100.0)) {
        throw InputError(path + ": link '" + name +
                         "': a collision box's size must be in (0, 100) m");
      }
    }
  }
}

}  // namespace

kinematics::RobotModel LoadRobotModel(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path, 4u << 20);  // a robot is kilobytes
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(std::string(bytes.begin(), bytes.end()));
  if (!model) throw InputError(path + ": not a valid URDF (urdfdom could not parse it)");
  CheckTreeAndValues(path, *model);
  kinematics::RobotModel robot;
  robot.name = model->getName();
  if (!model->getLink("base_link")) throw InputError(path + ": no link 'base_link' (frame B)");
  const urdf::LinkConstSharedPtr body = model->getLink("body");
  if (!body || !body->collision || !body->collision->geometry ||
      body->collision->geometry->type != urdf::Geometry::BOX) {
    throw InputError(path + ": link 'body' needs a box collision geometry (the body's size)");
  }
  const auto* box = static_cast<const urdf::Box*>(body->collision->geometry.get());
  robot.body_size_m = {box->dim.x, box->dim.y, box->dim.z};
  robot.body_centre_B =
      (ChainTransform(*model, "body") * ToIsometry(body->collision->origin)).translation();
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  std::vector<std::string> hands, feet;
  for (const auto& link : links) {
    if (EndsWith(link->name, "_hand_tip")) hands.push_back(link->name);
    if (EndsWith(link->name, "_foot")) feet.push_back(link->name);
  }
  std::sort(hands.begin(), hands.end());
  std::sort(feet.begin(), feet.end());
  if (hands.size() != 2) {
    throw InputError(path +
                     ": needs exactly two links named '*_hand_tip' (the gripping legs), "
                     "found " +
                     std::to_string(hands.size()));
  }
  for (const auto& tip : hands) robot.legs.push_back(LoadLeg(path, *model, tip, true));
  for (const auto& tip : feet) robot.legs.push_back(LoadLeg(path, *model, tip, false));
  const bool first_left = robot.legs[0].p_BH.y() > robot.legs[1].p_BH.y();
  robot.left_hand = first_left ? 0 : 1;
  robot.right_hand = first_left ? 1 : 0;
  if (!model->getLink("depth_camera_optical")) {
    throw InputError(path + ": no link 'depth_camera_optical' (the depth sensor's frame C)");
  }
  robot.X_BC = ChainTransform(*model, "depth_camera_optical");
  return robot;
}

}  // namespace planegrip::io
