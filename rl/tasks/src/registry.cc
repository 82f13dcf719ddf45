#include "rl/robots/registry.h"

#include <string>

#include "common/fields.h"
#include "rl/robots/umv_robot.h"

namespace rl {
namespace {

std::unique_ptr<Robot> MakeUmv(const umv::UmvParams& params) {
  return std::make_unique<UmvRobot>(params);
}

constexpr RobotEntry kRobots[] = {
    {"umv", &MakeUmv},
};

}  // namespace

std::span<const RobotEntry> Robots() { return kRobots; }

std::unique_ptr<Robot> MakeRobot(const umv::UmvParams& params, std::string_view name) {
  std::string known;
  for (const RobotEntry& r : kRobots) {
    if (r.name == name) return r.make(params);
    known += (known.empty() ? "" : ", ") + std::string(r.name);
  }
  throw common::ConfigError("robot \"" + std::string(name) + "\": unknown; the robots are " +
                            known + " (rl/tasks/src/registry.cc)");
}

}  // namespace rl
