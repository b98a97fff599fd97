#include "mobimo/bci/synth.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace mobimo::bci {
namespace {

constexpr std::array<std::string_view, kTaskCount> kTaskNames = {"right_hand", "feet", "rotation",
                                                                 "words", "rest"};

struct Electrode {
  std::string name;
  Eigen::Vector2d position;
};

// 10-10 rows by their angle from the vertex (Cz), in units of the 90-degree ring: Fp 1 ... O -1
std::vector<Electrode> buildElectrodes() {
  const std::vector<std::pair<std::string, double>> rows = {
      {"AF", 0.75},  {"F", 0.5},  {"FC", 0.25}, {"C", 0.0},
      {"CP", -0.25}, {"P", -0.5}, {"PO", -0.75}};
  std::vector<Electrode> out;
  const auto add = [&](const std::string& n, double x, double y) { out.push_back({n, {x, y}}); };
  const double s18 = std::sin(std::numbers::pi / 10), c18 = std::cos(std::numbers::pi / 10);
  add("Fp1", -s18, c18);
  add("Fpz", 0, 1);
  add("Fp2", s18, c18);
  const std::map<std::string, std::vector<int>> numbers = {
      {"AF", {7, 3, 0, 4, 8}},
      {"F", {7, 5, 3, 1, 0, 2, 4, 6, 8}},
      {"FC", {7, 5, 3, 1, 0, 2, 4, 6, 8}},
      {"C", {7, 5, 3, 1, 0, 2, 4, 6, 8}},
      {"CP", {7, 5, 3, 1, 0, 2, 4, 6, 8}},
      {"P", {9, 7, 5, 3, 1, 0, 2, 4, 6, 8, 10}},
      {"PO", {7, 3, 0, 4, 8}}};
  for (const auto& [row, y] : rows) {
    for (const int n : numbers.at(row)) {
      std::string name = row;
      if (n == 7 || n == 8) {
        // the outer ring: FT7, T7, TP7 (F7, P7, AF7, PO7 keep their row letters)
        if (row == "FC") name = "FT";
        if (row == "C") name = "T";
        if (row == "CP") name = "TP";
      }
      name += n == 0 ? "z" : std::to_string(n);
      const double m = n == 0 ? 0.0 : (n + 1) / 2;  // 1,2 -> 1; 3,4 -> 2; ...
      const double side = n == 0 ? 0.0 : (n % 2 == 1 ? -1.0 : 1.0);
      add(name, side * m / 4.0 * std::sqrt(1 - y * y), y);
    }
  }
  add("O1", -s18, -c18);
  add("Oz", 0, -1);
  add("O2", s18, -c18);
  add("Iz", 0, -1.25);
  return out;
}

const std::vector<Electrode>& electrodes() {
  static const std::vector<Electrode> table = buildElectrodes();  // immutable after first use
  return table;
}

double sq(double x) {
  return x * x;
}

}  // namespace

std::string_view taskName(MentalTask task) {
  return kTaskNames[static_cast<std::size_t>(task)];
}

std::optional<MentalTask> parseTask(std::string_view name) {
  for (int k = 0; k < kTaskCount; ++k) {
    if (kTaskNames[static_cast<std::size_t>(k)] == name) return static_cast<MentalTask>(k);
  }
  return std::nullopt;
}

const std::vector<std::string>& electrodeNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Electrode& e : electrodes()) n.push_back(e.name);
    return n;
  }();
  return names;
}

Eigen::Vector2d electrodePosition(std::string_view name) {
  for (const Electrode& e : electrodes()) {
    if (e.name == name) return e.position;
  }
  throw std::invalid_argument("unknown electrode '" + std::string(name) + "'");
}

EegSynthesizer::EegSynthesizer(const SynthOptions& options, std::uint64_t noise_seed)
    : options_(options) {
  if (options.rate_hz <= 0) throw std::invalid_argument("synth: rate must be positive");
  if (options.separability < 0) throw std::invalid_argument("synth: separability must be >= 0");
  // anatomy and rhythm frequencies: from the subject seed only
  std::mt19937_64 subject(options.subject_seed * 7919 + 17);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> jitter(0.0, 0.04);
  const double iaf = 9.0 + 2.5 * uni(subject);  // individual alpha frequency
  const double beta_f = 18.0 + 6.0 * uni(subject);
  std::vector<double> strength(kTaskCount);
  for (double& s : strength) s = 0.75 + 0.5 * uni(subject);
  // sessions: electrode gains and a frequency drift
  std::mt19937_64 session(options.subject_seed * 104729 +
                          static_cast<std::uint64_t>(options.session) * 31 + 5);
  std::normal_distribution<double> g(0.0, 1.0);
  const double drift = 0.3 * g(session);

  const std::vector<std::string>& names = electrodeNames();
  const long n_el = static_cast<long>(names.size());
  struct Placed {
    Source source;
    Eigen::Vector2d at;
    double spread;
  };
  std::vector<Placed> placed;
  const auto rhythm = [&](const char* where, double hz, double amp, double bandwidth_hz,
                          std::array<double, kTaskCount> change) {
    Source s;
    const double r = std::exp(-std::numbers::pi * bandwidth_hz / options.rate_hz);
    const double w = 2 * std::numbers::pi * hz / options.rate_hz;
    s.a1 = 2 * r * std::cos(w);
    s.a2 = -r * r;
    // unit stationary variance of y_t = a1 y_{t-1} + a2 y_{t-2} + e_t
    const double var = (1 - s.a2) / ((1 + s.a2) * (sq(1 - s.a2) - sq(s.a1)));
    s.drive = 1.0 / std::sqrt(var);
    s.amplitude = amp;
    for (int k = 0; k < kTaskCount; ++k) {
      s.change[static_cast<std::size_t>(k)] =
          change[static_cast<std::size_t>(k)] * strength[static_cast<std::size_t>(k)];
    }
    Eigen::Vector2d at = electrodePosition(where);
    at += Eigen::Vector2d(jitter(subject), jitter(subject));
    placed.push_back({s, at, 0.22});
  };
  //                                          right  feet  rot   words rest
  const double a = iaf + drift, mu = iaf + 1.0 + drift;
  rhythm("O1", a, 9.0, 1.5, {0, 0, 0, 0, 0.2});
  rhythm("O2", a, 9.0, 1.5, {0, 0, 0, 0, 0.2});
  rhythm("P3", a, 5.0, 1.5, {0, 0, -0.5, 0, 0.1});
  rhythm("Pz", a, 5.0, 1.5, {0, 0, -0.5, 0, 0.1});
  rhythm("P4", a, 5.0, 1.5, {0, 0, -0.55, 0, 0.1});
  rhythm("C3", mu, 5.0, 1.5, {-0.6, 0.1, 0, 0, 0});
  rhythm("C4", mu, 5.0, 1.5, {0.1, 0.1, 0, 0, 0});
  rhythm("Cz", mu, 4.0, 1.5, {0.1, -0.6, 0, 0, 0});
  rhythm("C3", beta_f + drift, 2.5, 3.0, {-0.5, 0, 0, 0, 0});
  rhythm("C4", beta_f + drift, 2.5, 3.0, {0, 0, 0, 0, 0});
  rhythm("Cz", beta_f + drift, 2.0, 3.0, {0, -0.5, 0, 0, 0});
  rhythm("P4", 6.0 + drift, 1.5, 2.0, {0, 0, 0.8, 0, 0});
  rhythm("Fz", 6.0 + drift, 2.0, 2.0, {0, 0, 0, 0.7, 0});
  rhythm("F7", beta_f + 2 + drift, 1.5, 4.0, {0, 0, 0, 0.8, 0});
  rhythm("FC5", beta_f + 2 + drift, 1.5, 4.0, {0, 0, 0, 0.8, 0});
  // 1/f background: sources spread over the scalp
  for (int k = 0; k < 24; ++k) {
    Source s;
    s.pink = true;
    s.amplitude = 5.0;
    const double ang = 2 * std::numbers::pi * uni(subject), rad = std::sqrt(uni(subject));
    placed.push_back({s, {rad * std::cos(ang), rad * std::sin(ang)}, 0.4});
  }
  mixing_.resize(n_el, static_cast<long>(placed.size()));
  for (std::size_t k = 0; k < placed.size(); ++k) {
    for (long e = 0; e < n_el; ++e) {
      const double d2 =
          (electrodePosition(names[static_cast<std::size_t>(e)]) - placed[k].at).squaredNorm();
      mixing_(e, static_cast<long>(k)) =
          static_cast<float>(std::exp(-d2 / (2 * sq(placed[k].spread))));
    }
    sources_.push_back(placed[k].source);
  }
  gains_.resize(n_el);
  blink_weights_.resize(n_el);
  for (long e = 0; e < n_el; ++e) {
    gains_(e) = static_cast<float>(std::max(0.5, 1.0 + 0.1 * g(session)));
    const double d2 =
        (electrodePosition(names[static_cast<std::size_t>(e)]) - Eigen::Vector2d(0, 1.1))
            .squaredNorm();
    blink_weights_(e) = static_cast<float>(std::exp(-d2 / (2 * sq(0.35))));
  }
  rng_.seed(noise_seed * 2654435761ULL + options.subject_seed * 97 +
            static_cast<std::uint64_t>(options.session) * 13 + 1);
}

Eigen::MatrixXf EegSynthesizer::generate(MentalTask task, long samples) {
  const long n_el = mixing_.rows();
  Eigen::MatrixXf s(static_cast<long>(sources_.size()), samples);
  Eigen::MatrixXf blink(1, samples);
  const double fade = 1.0 / (0.5 * options_.rate_hz);  // 0.5-s ramps
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double p_blink = options_.blink_rate_hz / options_.rate_hz;
  for (long t = 0; t < samples; ++t) {
    for (int k = 0; k < kTaskCount; ++k) {
      double& l = level_[static_cast<std::size_t>(k)];
      l = k == static_cast<int>(task) ? std::min(1.0, l + fade) : std::max(0.0, l - fade);
    }
    for (std::size_t k = 0; k < sources_.size(); ++k) {
      Source& src = sources_[k];
      const double e = gauss_(rng_);
      double v = 0;
      if (src.pink) {
        // Paul Kellet's pink filter (1/f within 0.5 dB above ~10 Hz at 44 kHz; here a 1/f
        // slope over the EEG band at 250 Hz), normalised to about unit variance
        auto& p = src.p;
        p[0] = 0.99886 * p[0] + e * 0.0555179;
        p[1] = 0.99332 * p[1] + e * 0.0750759;
        p[2] = 0.96900 * p[2] + e * 0.1538520;
        p[3] = 0.86650 * p[3] + e * 0.3104856;
        p[4] = 0.55000 * p[4] + e * 0.5329522;
        p[5] = -0.7616 * p[5] - e * 0.0168980;
        v = (p[0] + p[1] + p[2] + p[3] + p[4] + p[5] + p[6] + e * 0.5362) * 0.25;
        p[6] = e * 0.115926;
      } else {
        const double y = src.a1 * src.y1 + src.a2 * src.y2 + src.drive * e;
        src.y2 = src.y1;
        src.y1 = y;
        v = y;
      }
      double m = 1.0;
      for (int c = 0; c < kTaskCount; ++c) {
        m += level_[static_cast<std::size_t>(c)] * options_.separability *
             src.change[static_cast<std::size_t>(c)];
      }
      s(static_cast<long>(k), t) = static_cast<float>(src.amplitude * std::max(0.05, m) * v);
    }
    // eye blinks: Poisson onsets, raised-cosine shape of 0.3-0.4 s, 80-150 uV at Fpz
    if (blink_left_ <= 0 && uni(rng_) < p_blink) {
      blink_length_ = (0.3 + 0.1 * uni(rng_)) * options_.rate_hz;
      blink_left_ = blink_length_;
      blink_amplitude_ = 80.0 + 70.0 * uni(rng_);
    }
    if (blink_left_ > 0) {
      const double phase = 1.0 - blink_left_ / blink_length_;
      blink(0, t) =
          static_cast<float>(blink_amplitude_ * 0.5 * (1 - std::cos(2 * std::numbers::pi * phase)));
      blink_left_ -= 1.0;
    } else {
      blink(0, t) = 0.0f;
    }
  }
  Eigen::MatrixXf out = mixing_ * s;
  out += blink_weights_ * blink;
  for (long t = 0; t < samples; ++t) {
    for (long e = 0; e < n_el; ++e)
      out(e, t) = gains_(e) * (out(e, t) + static_cast<float>(1.5 * gauss_(rng_)));
  }
  return out;
}

Recording synthesizeSession(const SynthOptions& options, const TrialSchedule& schedule,
                            std::uint64_t noise_seed) {
  if (schedule.trials <= 0 || schedule.task_s <= 0 || schedule.break_min_s < 0 ||
      schedule.break_max_s < schedule.break_min_s) {
    throw std::invalid_argument("synth: bad trial schedule");
  }
  EegSynthesizer synth(options, noise_seed);
  std::mt19937_64 order(noise_seed * 31337 + options.subject_seed * 7 +
                        static_cast<std::uint64_t>(options.session));
  std::vector<MentalTask> tasks;
  for (int k = 0; k < schedule.trials; ++k)
    tasks.push_back(static_cast<MentalTask>(k % kTaskCount));
  std::shuffle(tasks.begin(), tasks.end(), order);
  std::uniform_real_distribution<double> pause(schedule.break_min_s, schedule.break_max_s);
  std::vector<Eigen::MatrixXf> pieces;
  Recording rec;
  rec.channels = electrodeNames();
  rec.rate_hz = options.rate_hz;
  long t = 0;
  const auto append = [&](MentalTask task, double seconds) {
    const long n = std::lround(seconds * options.rate_hz);
    pieces.push_back(synth.generate(task, n));
    t += n;
  };
  append(MentalTask::Rest, 2.0);
  for (const MentalTask task : tasks) {
    rec.annotations.push_back(
        {static_cast<double>(t) / options.rate_hz, schedule.task_s, std::string(taskName(task))});
    append(task, schedule.task_s);
    append(MentalTask::Rest, pause(order));
  }
  rec.data.resize(static_cast<long>(electrodeNames().size()), t);
  long at = 0;
  for (const Eigen::MatrixXf& p : pieces) {
    rec.data.middleCols(at, p.cols()) = p;
    at += p.cols();
  }
  return rec;
}

}  // namespace mobimo::bci
