#include "rl/tasks/curriculum.h"

#include <algorithm>

namespace rl {

bool Curriculum::AddStunts(int triggered, int succeeded) {
  if (done()) return false;
  window_triggered_ += triggered;
  window_succeeded_ += succeeded;
  if (window_triggered_ < config_.window) return false;
  const bool changed = Decide(window_succeeded_ >= config_.promote_at * window_triggered_,
                              window_succeeded_ < config_.demote_below * window_triggered_);
  window_triggered_ = window_succeeded_ = 0;
  return changed;
}

bool Curriculum::AddEvaluation(double success_rate) {
  if (done()) return false;
  return Decide(success_rate >= config_.promote_at, success_rate < config_.demote_below);
}

bool Curriculum::Decide(bool promote, bool demote) {
  const double before = level_;
  if (promote) {
    const double higher = level_ + config_.height_step;
    level_ = higher > 1.0 - 1e-9 ? 1.0 : higher;  // 0.4 + 6 x 0.1 is 0.9999999999999999
  } else if (demote) {
    const CurriculumConfig& c = config_;
    const double floor = c.height_min > 0.0 ? std::min(c.height_min, c.height_start) : c.height_start;
    level_ = std::min(before, std::max(floor, level_ - c.height_step));  // never up
  }
  return level_ != before;
}

}  // namespace rl
