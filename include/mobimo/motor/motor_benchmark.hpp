#pragma once
// The weight-learning benchmark (`mobimo motor bench`): learnJointWeights() timed on a
// synthetic pouring trial (proximal weight profile, motor noise, seed 3) of the standard left
// arm, CPU time of this process per learning, median of the repetitions (the goal: 10 s at
// 120 Hz in <= 2 s on one core). JSON form beside it (toJson).
#include <mobimo/motor/weight_learning.hpp>

#include <nlohmann/json.hpp>

#include <vector>

namespace mobimo::motor {

struct MotorBenchmarkOptions {
  double duration_s = 10.0;  ///< trial length, > 0.05
  double rate_hz = 120.0;    ///< frame rate, > 0
  int repeat = 3;            ///< learnings timed, >= 1
  LearningMethod method = LearningMethod::Refined;
};

struct MotorBenchmark {
  MotorBenchmarkOptions options;
  int frames = 0;
  std::vector<double> cpu_s, wall_s;  ///< per repetition [s]
  double cpu_s_median = 0.0, wall_s_median = 0.0;
  WeightLearningResult result;  ///< of the last repetition (all are equal: deterministic)
};

/// Runs the benchmark; throws std::invalid_argument on options out of range.
MotorBenchmark benchmark(const MotorBenchmarkOptions& options = {});

/// frames, rate_hz, learner, repeat, cpu_s_median, wall_s_median, cpu_s, controller_runs,
/// cpu_ms_per_controller_run, ee_tracking_error_cm, joint_rmse_rad.
nlohmann::json toJson(const MotorBenchmark& benchmark);

}  // namespace mobimo::motor
