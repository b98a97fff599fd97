// mobimo.motor: joint-weight learning of recorded arm motions on the 19-DOF upper body (seed
// Chapter 3, Algorithms 1-2 and the refined learner).
#include "bindings.hpp"

#include <mobimo/motor/study.hpp>
#include <mobimo/motor/upper_body_model.hpp>
#include <mobimo/motor/weight_learning.hpp>

namespace mobimo::python {

namespace {

namespace mo = mobimo::motor;

mo::Side sideOf(const std::string& name) {
  const auto side = mo::sideFromName(name);
  if (!side) throw std::invalid_argument("side must be 'left' or 'right', not '" + name + "'");
  return *side;
}

mo::TrialWeights learn(const std::string& path, const std::string& side,
                       const std::string& learner) {
  const auto method = mo::learningMethodFromName(learner);
  if (!method)
    throw std::invalid_argument("learner must be 'seed' or 'refined', not '" + learner + "'");
  mo::WeightLearningParams params;
  params.method = *method;
  const mo::Side arm = sideOf(side);
  py::gil_scoped_release release;
  return mo::learnRecordingFile(path, arm, params);
}

std::vector<std::string> jointNames() {
  const auto& names = mo::upperBodyJointNames();
  return {names.begin(), names.end()};
}

}  // namespace

void bindMotor(py::module_& m) {
  m.doc() =
      "Motor control analysis (seed Chapter 3): an MVNX arm motion mapped onto the 19-DOF "
      "upper body, tracked by the weighted DLS controller, joint weights learned.";
  py::class_<mo::WeightLearningResult>(m, "WeightLearningResult")
      .def_property_readonly("learner",
                             [](const mo::WeightLearningResult& r) {
                               return std::string(mo::learningMethodName(r.method));
                             })
      .def_readonly("weights", &mo::WeightLearningResult::weights,
                    "Learned weights (dim 19, upper_body_joint_names order).")
      .def_readonly("iterations", &mo::WeightLearningResult::iterations)
      .def_readonly("controller_runs", &mo::WeightLearningResult::controller_runs)
      .def_readonly("updates", &mo::WeightLearningResult::updates)
      .def_readonly("tracking_error_m", &mo::WeightLearningResult::tracking_error_m)
      .def_readonly("joint_rmse_rad", &mo::WeightLearningResult::joint_rmse_rad)
      .def_readonly("joint_rmse_all_rad", &mo::WeightLearningResult::joint_rmse_all_rad)
      .def_readonly("joint_mean_abs_rad", &mo::WeightLearningResult::joint_mean_abs_rad)
      .def_readonly("joint_rmse", &mo::WeightLearningResult::joint_rmse,
                    "Per-joint RMSE with the final weights [rad], dim 19.")
      .def_property_readonly(
          "seed",
          [](const mo::WeightLearningResult& r) -> std::optional<mo::WeightLearningResult> {
            if (!r.seed) return std::nullopt;
            return *r.seed;
          },
          "The refined learner's starting point (Algorithms 1-2 alone), or None.");
  py::class_<mo::TrialWeights>(m, "TrialWeights")
      .def_readonly("file", &mo::TrialWeights::file)
      .def_readonly("subject", &mo::TrialWeights::subject)
      .def_readonly("weights", &mo::TrialWeights::weights)
      .def_readonly("tracking_error_m", &mo::TrialWeights::tracking_error_m)
      .def_readonly("joint_rmse_rad", &mo::TrialWeights::joint_rmse_rad)
      .def_readonly("iterations", &mo::TrialWeights::iterations)
      .def_readonly("runtime_s", &mo::TrialWeights::runtime_s)
      .def_readonly("learned", &mo::TrialWeights::learned);
  m.def("learn", &learn, py::arg("path"), py::arg("side") = "left", py::arg("learner") = "refined",
        "Read an MVNX recording, scale the model from its T-pose, map the arm and learn the joint "
        "weights, as `mobimo motor learn FILE --json` (learner 'refined' or 'seed').");
  m.def("upper_body_joint_names", &jointNames, "The 19 joints of the upper-body model, in order.");
  m.def("subject_of_file", &mo::subjectOfFile, py::arg("path"),
        "Subject id of a recording: its stem up to the first '_'.");
}

}  // namespace mobimo::python
