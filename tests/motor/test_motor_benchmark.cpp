// motor::benchmark() (behind `mobimo motor bench`): a short synthetic trial has duration * rate + 1
// frames, every repetition is timed, the learning tracks the hand like the tested learner
// does, and options out of range are errors.
#include <mobimo/motor/motor_benchmark.hpp>

#include <gtest/gtest.h>

#include <stdexcept>

namespace motor = mobimo::motor;

TEST(MotorBenchmark, ShortTrialIsTimedAndTracked) {
  motor::MotorBenchmarkOptions options;
  options.duration_s = 1.0;
  options.rate_hz = 60.0;
  options.repeat = 2;
  const motor::MotorBenchmark b = motor::benchmark(options);
  EXPECT_EQ(b.frames, 61);  // samples at 0, 1/60, ..., 1 s
  ASSERT_EQ(b.cpu_s.size(), 2u);
  ASSERT_EQ(b.wall_s.size(), 2u);
  EXPECT_GE(b.cpu_s_median, 0.0);
  EXPECT_GT(b.result.controller_runs, 0);
  EXPECT_LT(b.result.tracking_error_m, 0.02);  // the learned weights track the synthetic hand
  const nlohmann::json json = motor::toJson(b);
  EXPECT_EQ(json["frames"], 61);
  EXPECT_EQ(json["learner"], "refined");
  EXPECT_EQ(json["cpu_s"].size(), 2u);
  EXPECT_NEAR(json["cpu_ms_per_controller_run"].get<double>(),
              1e3 * b.cpu_s_median / b.result.controller_runs, 1e-9);
}

TEST(MotorBenchmark, OptionsOutOfRangeAreErrors) {
  motor::MotorBenchmarkOptions options;
  options.repeat = 0;
  EXPECT_THROW(motor::benchmark(options), std::invalid_argument);
  options = {};
  options.duration_s = 0.0;
  EXPECT_THROW(motor::benchmark(options), std::invalid_argument);
  options = {};
  options.rate_hz = -1.0;
  EXPECT_THROW(motor::benchmark(options), std::invalid_argument);
}
