// mobimo.bci: EEG recordings (EDF+/BDF+ read and write, GDF read), the synthetic EEG of the
// seed's five mental tasks (Section 6.2), the FBCSP + shrinkage-LDA pieces and decoder training
// as `mobimo bci info|synth|train` run them. Samples are (channels, samples) float32 [uV].
#include "bindings.hpp"

#include <mobimo/bci/experiments.hpp>
#include <mobimo/bci/fbcsp.hpp>
#include <mobimo/bci/synth.hpp>

namespace mobimo::python {

namespace {

namespace bc = mobimo::bci;

// A JSON value as json.loads gives it (toPython is in the other extension, core.cpp).
py::object fromJson(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

bc::Recording makeRecording(std::vector<std::string> channels, double rate_hz,
                            const Eigen::Ref<const Eigen::MatrixXf>& data,
                            const std::vector<bc::Annotation>& annotations) {
  if (static_cast<Eigen::Index>(channels.size()) != data.rows())
    throw std::invalid_argument("data: " + std::to_string(data.rows()) + " rows for " +
                                std::to_string(channels.size()) + " channels");
  if (!(rate_hz > 0)) throw std::invalid_argument("rate_hz must be positive");
  bc::Recording r;
  r.channels = std::move(channels);
  r.rate_hz = rate_hz;
  r.data = data;
  r.annotations = annotations;
  return r;
}

bc::EdfFlavor flavorOf(const std::string& name) {
  if (name == "edf+") return bc::EdfFlavor::EdfPlus;
  if (name == "bdf+") return bc::EdfFlavor::BdfPlus;
  throw std::invalid_argument("flavor must be 'edf+' or 'bdf+', not '" + name + "'");
}

bc::Recording synthesize(std::uint64_t subject_seed, int session, int trials, double separability,
                         std::uint64_t noise_seed, double rate_hz) {
  if (trials <= 0) throw std::invalid_argument("trials must be positive");
  bc::SynthOptions o;
  o.subject_seed = subject_seed;
  o.session = session;
  o.separability = separability;
  o.rate_hz = rate_hz;
  bc::TrialSchedule schedule;
  schedule.trials = trials;
  py::gil_scoped_release release;
  return bc::synthesizeSession(o, schedule, noise_seed);
}

bc::DecoderTrainingResult train(const std::vector<std::string>& files,
                                const std::vector<std::string>& test, double holdout,
                                const std::string& net, const std::string& out, int epochs,
                                std::uint64_t seed, bool fbcsp_peer) {
  bc::DecoderTrainingOptions o;
  o.files = files;
  o.test = test;
  o.holdout = holdout;
  o.net = net;
  o.out = out;
  o.epochs = epochs;
  o.seed = seed;
  o.fbcsp_peer = fbcsp_peer;
  py::gil_scoped_release release;
  return bc::trainDecoder(o);
}

}  // namespace

void bindBci(py::module_& m) {
  m.doc() =
      "Brain-computer interface (seed Section 6.2, docs/bci.md): EEG files (EDF+/BDF+/GDF), "
      "synthetic EEG of the five mental tasks, FBCSP + shrinkage LDA, decoder training. "
      "SignalError: 'FILE: reason'. Reading, synthesis and training release the GIL.";

  py::class_<bc::Annotation>(m, "Annotation")
      .def(py::init([](double onset_s, double duration_s, std::string text) {
             return bc::Annotation{onset_s, duration_s, std::move(text)};
           }),
           py::arg("onset_s"), py::arg("duration_s") = -1.0, py::arg("text") = "")
      .def_readonly("onset_s", &bc::Annotation::onset_s)
      .def_readonly("duration_s", &bc::Annotation::duration_s, "Negative: no duration.")
      .def_readonly("text", &bc::Annotation::text);
  py::class_<bc::Recording>(m, "Recording")
      .def(py::init(&makeRecording), py::arg("channels"), py::arg("rate_hz"), py::arg("data"),
           py::arg("annotations") = std::vector<bc::Annotation>{},
           "A recording from (channels, samples) data [uV].")
      .def_readonly("channels", &bc::Recording::channels)
      .def_readonly("rate_hz", &bc::Recording::rate_hz)
      .def_readonly("data", &bc::Recording::data, "(channels, samples) float32 [uV].")
      .def_readonly("annotations", &bc::Recording::annotations)
      .def_property_readonly("samples", &bc::Recording::samples)
      .def_property_readonly("duration_s", &bc::Recording::durationS)
      .def("channel_index", &bc::Recording::channelIndex, py::arg("name"),
           "Index of a 10-20 channel name (case-insensitive), or None.");

  py::class_<bc::ChannelInfo>(m, "ChannelInfo")
      .def_readonly("name", &bc::ChannelInfo::name)
      .def_readonly("rate_hz", &bc::ChannelInfo::rate_hz)
      .def_readonly("samples", &bc::ChannelInfo::samples)
      .def_readonly("unit", &bc::ChannelInfo::unit)
      .def_readonly("physical_min", &bc::ChannelInfo::physical_min)
      .def_readonly("physical_max", &bc::ChannelInfo::physical_max);
  py::class_<bc::RecordingInfo>(m, "RecordingInfo")
      .def_readonly("format", &bc::RecordingInfo::format)
      .def_readonly("channels", &bc::RecordingInfo::channels)
      .def_readonly("duration_s", &bc::RecordingInfo::duration_s)
      .def_readonly("annotations", &bc::RecordingInfo::annotations);
  m.def("read_info", &bc::readInfo, py::arg("path"), ReleaseGil(),
        "Header facts and annotations (format from the file's first bytes).");
  m.def(
      "info_json",
      [](const std::string& path) {
        nlohmann::json j;
        {
          py::gil_scoped_release release;
          j = bc::toJson(bc::readInfo(path), path);
        }
        return fromJson(j);
      },
      py::arg("path"), "The object `mobimo bci info FILE --json` prints.");
  m.def("read", &bc::readRecording, py::arg("path"), py::arg("rate_hz") = std::nullopt,
        ReleaseGil(),
        "All signals at one rate (resampled to rate_hz when given), converted to uV.");
  m.def(
      "write_edf",
      [](const std::string& path, const bc::Recording& recording, const std::string& flavor) {
        const bc::EdfFlavor f = flavorOf(flavor);
        py::gil_scoped_release release;
        bc::writeEdf(path, recording, f);
      },
      py::arg("path"), py::arg("recording"), py::arg("flavor") = "edf+",
      "Write EDF+ (16 bit) or BDF+ (24 bit), one-second records, annotations included.");

  m.def(
      "task_names",
      [] {
        std::vector<std::string> names;
        for (int k = 0; k < bc::kTaskCount; ++k)
          names.emplace_back(bc::taskName(static_cast<bc::MentalTask>(k)));
        return names;
      },
      "The five mental tasks in the seed's order (the cue annotations).");
  m.def("electrode_names", &bc::electrodeNames, "The 64 electrodes (10-10 system).");
  m.def(
      "electrode_position", [](const std::string& name) { return bc::electrodePosition(name); },
      py::arg("name"), "Position on the unit disc (Cz at the centre, x right, y nose).");
  m.def("synthesize_session", &synthesize, py::arg("subject_seed") = 1, py::arg("session") = 0,
        py::arg("trials") = 100, py::arg("separability") = 1.0, py::arg("noise_seed") = 0,
        py::arg("rate_hz") = 250.0,
        "One session of synthetic 64-channel EEG, trials cued by annotations (as `mobimo bci "
        "synth`).");

  m.def(
      "ledoit_wolf",
      [](const Eigen::MatrixXd& centred) {
        double shrinkage = 0.0;
        Eigen::MatrixXd covariance = bc::ledoitWolf(centred, &shrinkage);
        return py::make_tuple(covariance, shrinkage);
      },
      py::arg("centred"),
      "(covariance, shrinkage) of the rows of a centred (samples, features) array, Ledoit-Wolf "
      "as scikit-learn.");
  m.def("csp_filters", &bc::cspFilters, py::arg("class_cov"), py::arg("rest_cov"),
        py::arg("pairs") = 2,
        "CSP filters (columns): the `pairs` largest, then the `pairs` smallest generalised "
        "eigenvalues of C_k w = lambda (C_k + C_rest) w.");

  py::class_<bc::DecoderTrainingResult>(m, "DecoderTrainingResult")
      .def_readonly("net", &bc::DecoderTrainingResult::net)
      .def_readonly("model", &bc::DecoderTrainingResult::model)
      .def_readonly("accuracy", &bc::DecoderTrainingResult::accuracy)
      .def_readonly("confusion", &bc::DecoderTrainingResult::confusion)
      .def_readonly("trials_test", &bc::DecoderTrainingResult::trials_test)
      .def_readonly("fbcsp_accuracy", &bc::DecoderTrainingResult::fbcsp_accuracy)
      .def_readonly("train_s", &bc::DecoderTrainingResult::train_s)
      .def(
          "to_json", [](const bc::DecoderTrainingResult& r) { return fromJson(bc::toJson(r)); },
          "The object `mobimo bci train --json` prints.");
  m.def("train", &train, py::arg("files"), py::arg("test") = std::vector<std::string>{},
        py::arg("holdout") = 0.2, py::arg("net") = "fbcsp", py::arg("out") = "",
        py::arg("epochs") = 30, py::arg("seed") = 1, py::arg("fbcsp_peer") = true,
        "Train a decoder (net 'fbcsp', 'hybrid', 'deep4' or 'shallow') on the files, test on "
        "`test` or the last `holdout` of each file, save it to `out`, as `mobimo bci train`.");
}

}  // namespace mobimo::python
