// The one place that makes a robot: every robot a task can run on, by name (as mjpc's list of
// tasks). The runner, the evaluation and the DDS service build their environments' robots
// here, so a second robot is its rl::Robot file (as robots/umv_robot.h) and one line in
// Robots() (rl/tasks/src/registry.cc).
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "rl/robot.h"
#include "umv_model/params.h"

namespace rl {

/// A robot built from its parameters (the UMV's file format, umv_model/params/umv.yaml).
struct RobotEntry {
  std::string_view name;
  std::unique_ptr<Robot> (*make)(const umv::UmvParams& params);
};

/// Every robot, the default (the UMV) first.
std::span<const RobotEntry> Robots();

/// The robot `name`; throws common::ConfigError naming the known ones for another name.
std::unique_ptr<Robot> MakeRobot(const umv::UmvParams& params, std::string_view name = "umv");

}  // namespace rl
