// The curriculum's rule (task.curriculum): when the stunt's level steps up or back.
#pragma once

#include "rl/config.h"

namespace rl {

/// The curriculum level, the guideline's height scale in [height_start, 1] (the stunt at a
/// level: StuntAtLevel, rl/tasks/lineride.h), and its rule: a success rate of at least
/// promote_at promotes by height_step up to 1, one below demote_below steps back as far as
/// height_min (or height_start). The rate is that of a window of `window` training stunts,
/// each window afresh, or with eval_episodes that of an evaluation every eval_every
/// iterations (the runner runs it).
class Curriculum {
 public:
  explicit Curriculum(const CurriculumConfig& config)
      : config_(config), level_(config.height_start) {}

  double level() const { return level_; }
  bool done() const { return level_ >= 1.0; }
  /// Promotion on evaluations (curriculum.eval_episodes), and whether one is due after
  /// `iteration` iterations.
  bool evaluates() const { return config_.eval_episodes > 0; }
  bool EvaluationDue(int iteration) const {
    return evaluates() && !done() && iteration % config_.eval_every == 0;
  }

  /// An iteration's training stunts into the window; at its end the window's rate decides.
  /// Returns whether the level changed.
  bool AddStunts(int triggered, int succeeded);
  /// An evaluation's success rate decides. Returns whether the level changed.
  bool AddEvaluation(double success_rate);

  /// For checkpoints: the level and the open window.
  int window_triggered() const { return window_triggered_; }
  int window_succeeded() const { return window_succeeded_; }
  void Restore(double level, int window_triggered, int window_succeeded) {
    level_ = level;
    window_triggered_ = window_triggered;
    window_succeeded_ = window_succeeded;
  }

 private:
  bool Decide(bool promote, bool demote);

  CurriculumConfig config_;
  double level_;
  int window_triggered_ = 0, window_succeeded_ = 0;
};

}  // namespace rl
