#include "ugrasp/robot/model.hpp"

#include "ugrasp/core/error.hpp"

namespace ugrasp::robot {
namespace {

std::string list_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

}  // namespace

const KinematicChain* RobotModel::find_chain(std::string_view wanted) const {
  for (const auto& c : chains)
    if (c.name() == wanted) return &c;
  return nullptr;
}

const Hand* RobotModel::find_hand(std::string_view wanted) const {
  for (const auto& h : hands)
    if (h.name() == wanted) return &h;
  return nullptr;
}

std::vector<std::string> RobotModel::chain_names() const {
  std::vector<std::string> names;
  for (const auto& c : chains) names.push_back(c.name());
  for (const auto& h : hands)
    for (const auto& f : h.fingers()) names.push_back(h.name() + "." + f.name);
  return names;
}

const KinematicChain& RobotModel::chain(std::string_view wanted) const {
  if (const KinematicChain* c = find_chain(wanted)) return *c;
  const std::size_t dot = wanted.find('.');
  if (dot != std::string_view::npos)
    if (const Hand* h = find_hand(wanted.substr(0, dot))) {
      const int f = h->finger_index(wanted.substr(dot + 1));
      if (f >= 0) return h->fingers()[f].chain;
    }
  throw InputError(
      file, "no chain '" + std::string(wanted) + "' (known: " + list_names(chain_names()) + ")");
}

const Hand& RobotModel::hand(std::string_view wanted) const {
  if (const Hand* h = find_hand(wanted)) return *h;
  std::vector<std::string> names;
  for (const auto& x : hands) names.push_back(x.name());
  throw InputError(file,
                   "no hand '" + std::string(wanted) + "' (known: " + list_names(names) + ")");
}

const Camera& RobotModel::camera(std::string_view wanted) const {
  std::vector<std::string> names;
  for (const auto& c : cameras) {
    if (c.name == wanted) return c;
    names.push_back(c.name);
  }
  throw InputError(file,
                   "no camera '" + std::string(wanted) + "' (known: " + list_names(names) + ")");
}

}  // namespace ugrasp::robot
