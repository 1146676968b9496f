#include "ugrasp/robot/hand.hpp"

#include <stdexcept>

namespace ugrasp::robot {

Hand::Hand(std::string name, std::string arm_chain, std::vector<JointSpec> motors,
           std::vector<Finger> fingers, std::vector<CollisionShape> palm,
           std::vector<HandPosture> postures)
    : name_(std::move(name)),
      arm_chain_(std::move(arm_chain)),
      motors_(std::move(motors)),
      fingers_(std::move(fingers)),
      palm_(std::move(palm)),
      postures_(std::move(postures)) {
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
