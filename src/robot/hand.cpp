#include "ugrasp/robot/hand.hpp"

#include <cmath>
#include <stdexcept>

namespace ugrasp::robot {

Hand::Hand(std::string name, std::string arm_chain, std::vector<JointSpec> motors,
           std::vector<Finger> fingers, std::vector<CollisionShape> palm,
           std::vector<HandPosture> postures, std::optional<HandGraspSpec> grasp)
    : name_(std::move(name)),
      arm_chain_(std::move(arm_chain)),
      motors_(std::move(motors)),
      fingers_(std::move(fingers)),
      palm_(std::move(palm)),
      postures_(std::move(postures)),
      grasp_(std::move(grasp)) {
  for (const auto& f : fingers_) {
    if (f.chain.num_joints() != num_motors())
      throw std::invalid_argument(name_ + ": finger " + f.name + " is not driven by the motors");
    for (int j = 0; j < num_motors(); ++j)
      if (f.chain.joints()[j].name != motors_[j].name)
        throw std::invalid_argument(name_ + ": finger " + f.name + " joint names differ");
  }
  for (const auto& p : postures_)
    if (p.motors.size() != num_motors())
      throw std::invalid_argument(name_ + ": posture " + p.name + " has the wrong size");
  for (const auto& s : palm_)
    if (s.frame != 0) throw std::invalid_argument(name_ + ": palm shapes live in frame 0");
  if (grasp_) check_grasp_spec();
}

void Hand::check_grasp_spec() const {
  const HandGraspSpec& g = *grasp_;
  const auto bad = [&](const std::string& what) {
    throw std::invalid_argument(name_ + ": grasp: " + what);
  };
  if (std::abs(g.approach.norm() - 1.0) > 1e-6) bad("approach must be a unit vector");
  if (std::abs(g.closing.norm() - 1.0) > 1e-6) bad("closing must be a unit vector");
  if (std::abs(g.approach.dot(g.closing)) > 1e-6) bad("closing must be perpendicular to approach");
  (void)posture(g.open);  // throws std::out_of_range naming the known postures
  (void)posture(g.closed);
  if (g.finger_motors.size() != fingers_.size()) bad("finger_motors must list every finger");
  for (int f = 0; f < num_fingers(); ++f) {
    std::vector<bool> listed(num_motors(), false);
    for (int m : g.finger_motors[f]) {
      if (m < 0 || m >= num_motors()) bad("finger_motors." + fingers_[f].name + ": bad motor");
      listed[m] = true;
    }
    // Every motor a link of this finger is coupled to must be listed.
    for (const auto& link : fingers_[f].chain.links())
      for (int m = 0; m < num_motors(); ++m)
        if (m < static_cast<int>(link.coupling.size()) && link.coupling[m] != 0.0 && !listed[m])
          bad("finger_motors." + fingers_[f].name + " lacks motor " + motors_[m].name +
              ", which drives link " + link.name);
  }
}

JointVector Hand::lower() const {
  JointVector v(num_motors());
  for (int j = 0; j < num_motors(); ++j) v[j] = motors_[j].min;
  return v;
}

JointVector Hand::upper() const {
  JointVector v(num_motors());
  for (int j = 0; j < num_motors(); ++j) v[j] = motors_[j].max;
  return v;
}

int Hand::finger_index(std::string_view finger) const {
  for (int i = 0; i < num_fingers(); ++i)
    if (fingers_[i].name == finger) return i;
  return -1;
}

const JointVector& Hand::posture(std::string_view posture) const {
  std::string known;
  for (const auto& p : postures_) {
    if (p.name == posture) return p.motors;
    known += (known.empty() ? "" : ", ") + p.name;
  }
  throw std::out_of_range(name_ + ": no posture '" + std::string(posture) + "' (known: " + known +
                          ")");
}

}  // namespace ugrasp::robot
