#include <mobimo/motor/motor_benchmark.hpp>

#include <mobimo/motor/motion_mapping.hpp>
#include <mobimo/motor/synthetic_cohort.hpp>
#include <mobimo/motor/tracking_controller.hpp>
#include <mobimo/motor/upper_body_model.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <stdexcept>
#include <string>

namespace mobimo::motor {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

MotorBenchmark benchmark(const MotorBenchmarkOptions& options) {
  if (!(options.duration_s > 0.05) || !(options.rate_hz > 0.0) || options.repeat < 1)
    throw std::invalid_argument("--duration, --rate and --repeat must be positive");
  WeightLearningParams params;
  params.method = options.method;
  const UpperBodyModel model =
      buildUpperBodyModel(BodyDimensions::standard(Side::Left), Side::Left);
  // a synthetic pouring trial mapped like a recording
  MappedMotion motion;
  motion.dt = 1.0 / options.rate_hz;
  motion.q = synthesizeTrial(model, profileWeights(WeightProfile::Proximal), options.duration_s,
                             options.rate_hz, 0.004, 3);
  computeHandTrajectory(model, motion);
  MotorBenchmark out;
  out.options = options;
  out.frames = static_cast<int>(motion.frames());
  for (int r = 0; r < options.repeat; ++r) {
    TrackingController controller(model, motion);
    const std::clock_t cpu_start = std::clock();
    const auto start = std::chrono::steady_clock::now();
    out.result = learnJointWeights(controller, params);
    out.wall_s.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    out.cpu_s.push_back(static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC);
  }
  out.cpu_s_median = median(out.cpu_s);
  out.wall_s_median = median(out.wall_s);
  return out;
}

nlohmann::json toJson(const MotorBenchmark& b) {
  const double runs = std::max(1, b.result.controller_runs);
  return {{"frames", b.frames},
          {"rate_hz", b.options.rate_hz},
          {"learner", std::string(learningMethodName(b.options.method))},
          {"repeat", b.options.repeat},
          {"cpu_s_median", b.cpu_s_median},
          {"wall_s_median", b.wall_s_median},
          {"cpu_s", b.cpu_s},
          {"controller_runs", b.result.controller_runs},
          {"cpu_ms_per_controller_run", 1e3 * b.cpu_s_median / runs},
          {"ee_tracking_error_cm", b.result.tracking_error_m * 100.0},
          {"joint_rmse_rad", b.result.joint_rmse_rad}};
}

}  // namespace mobimo::motor
