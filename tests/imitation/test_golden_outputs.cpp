// Golden outputs of the imitation pipeline: for every shared recording (and the synthetic one-leg
// balance, which needs no shared data) and every variant the CLI offers, a hash of the joint
// trajectory exactly as `mobimo imitate --out traj.csv` writes it and a hash of the per-frame
// report (every FrameResult field except the timings, as exact hexadecimal floats). The values
// in golden/imitation_outputs.txt were produced by the pipeline before it was split into stages;
// a refactor must keep them byte for byte. A change of behaviour that is meant must regenerate
// them (MOBIMO_GOLDEN_UPDATE=FILE writes the table there) and say why in its commit.
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mocap_test_support.hpp"
#include "nao_test_robot.hpp"
#include "one_leg_balance.hpp"

namespace im = mobimo::imitation;

namespace {

/// FNV-1a, 64 bit: small, dependency-free and stable across platforms.
class Fnv1a {
 public:
  void add(const std::string& bytes) {
    for (const char c : bytes) {
      hash_ ^= static_cast<unsigned char>(c);
      hash_ *= 0x100000001b3ULL;
    }
  }
  std::string hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash_));
    return text;
  }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%a", value);
  return text;
}

/// Every field of the frame except mapping_ms, stabilization_ms, total_ms and cpu_ms.
std::string reportLine(const im::FrameResult& f) {
  std::ostringstream line;
  line << exact(f.time) << ' ' << f.index << ' ' << static_cast<int>(f.human_support) << ' '
       << static_cast<int>(f.robot_support) << ' ' << exact(f.human_offset) << ' '
       << exact(f.robot_offset) << ' ' << exact(f.achieved_offset);
  for (const auto* values : {&f.error, &f.reachable_error, &f.unreachable})
    for (const double v : *values) line << ' ' << exact(v);
  line << ' ' << exact(f.foot_crossing) << ' ' << f.ik_iterations << ' ' << f.stability.stable
       << f.stability.contacts_ok << ' ' << exact(f.stability.margin_m) << ' ' << f.held << ' '
       << f.retries << ' ' << f.legs_held << ' ' << exact(f.joint_speed_ratio) << '\n';
  return line.str();
}

/// The variants of `mobimo imitate` (its flags on top of the default, frame-by-frame or seed
/// parameters).
std::vector<std::pair<std::string, im::ImitationParams>> variants() {
  std::vector<std::pair<std::string, im::ImitationParams>> out;
  // the output before the joint speed limit became the default (issue 18): every variant
  // "+no-joint-speed-limit" is today's `--no-joint-speed-limit`, and its line is the one written
  // before that change, unchanged (only renamed)
  // and before the swing foot followed its own target in single support (issue 18, single-support
  // accuracy): "+swing-foot-relative" is `--swing-foot-relative`; both lines unchanged, renamed
  const std::string off = "+no-joint-speed-limit+swing-foot-relative";
  const auto before = [](im::ImitationParams p) {
    p = im::ImitationParams::withoutJointSpeedLimit(p);
    p.swing_foot_in_trunk_frame = false;
    return p;
  };
  out.emplace_back("default" + off, before({}));
  out.emplace_back("frame-by-frame" + off, before(im::ImitationParams::frameByFrame()));
  out.emplace_back("faithful", im::ImitationParams::faithful());
  const auto with = [&](const std::string& name,
                        const std::function<void(im::ImitationParams&)>& f) {
    im::ImitationParams p = before({});
    f(p);
    out.emplace_back(name + off, p);
  };
  with("arm-branch-seeds", [](im::ImitationParams& p) { p.arm_branch_seeds = true; });
  with("limit-arm-joint-speed", [](im::ImitationParams& p) { p.limit_arm_joint_speed = true; });
  with("arm-branch-seeds+limit-arm-joint-speed", [](im::ImitationParams& p) {
    p.arm_branch_seeds = true;
    p.limit_arm_joint_speed = true;
  });
  with("no-postprocess", [](im::ImitationParams& p) { p.postprocess = false; });
  with("no-keep-leg-height", [](im::ImitationParams& p) { p.keep_leg_height = false; });
  with("no-retry", [](im::ImitationParams& p) { p.retry_unstable = false; });
  with("capture-point-rate-0.5", [](im::ImitationParams& p) { p.capture_point_rate = 0.5; });
  // the experimental switches of the frame-by-frame controller (no CLI flag)
  with("upright-trunk", [](im::ImitationParams& p) {
    p.dynamic_stepping = false;
    p.upright_trunk = true;
  });
  with("limit-offset-acceleration", [](im::ImitationParams& p) {
    p.dynamic_stepping = false;
    p.limit_offset_acceleration = true;
  });
  // the defaults with the joint speed limit (written when it became the default; the one-leg
  // balance's "default" and "arm-branch-seeds" rewritten when the swing foot became free, the
  // line before is "swing-foot-relative")
  im::ImitationParams relative;
  relative.swing_foot_in_trunk_frame = false;
  out.emplace_back("swing-foot-relative", relative);
  out.emplace_back("default", im::ImitationParams{});
  out.emplace_back("frame-by-frame", im::ImitationParams::frameByFrame());
  im::ImitationParams seeds;
  seeds.arm_branch_seeds = true;
  out.emplace_back("arm-branch-seeds", seeds);
  // the swing foot's speed chosen on a tuning recording instead of the side kick (issue 18):
  // "+swing-foot-speed-0.3" are the "default" and "arm-branch-seeds" lines before, renamed
  for (auto [name, p] : {std::pair{std::string("default"), im::ImitationParams{}},
                         std::pair{std::string("arm-branch-seeds"), seeds}}) {
    p.swing_foot_speed = 0.3;
    out.emplace_back(name + "+swing-foot-speed-0.3", p);
  }
  // head gaze (issue 18, `--head-gaze`; off by default)
  im::ImitationParams gaze;
  gaze.follow_head_gaze = true;
  out.emplace_back("head-gaze", gaze);
  return out;
}

struct Outputs {
  std::size_t frames = 0, held = 0, single_support = 0, retried = 0;
  std::string trajectory_hash, report_hash;
};

Outputs imitate(const im::MocapRecording& recording, const im::ImitationParams& params,
                const std::string& csv_path) {
  const im::test::NaoTestRobot& robot = im::test::naoTestRobot();
  im::ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  // as `mobimo imitate`: without a reference posture the first frame calibrates
  pipeline.start(recording.metadata, recording.frames.empty() ? nullptr : &recording.frames[0]);
  Outputs out;
  Fnv1a report;
  {
    im::TrajectoryWriter writer(csv_path, robot.model);
    for (const im::MocapFrame& frame : recording.frames) {
      const im::FrameResult& f = pipeline.process(frame);
      report.add(reportLine(f));
      writer.write(frame.time, pipeline.configuration());
      ++out.frames;
      out.held += f.held ? 1 : 0;
      out.retried += f.retries > 0 ? 1 : 0;
      out.single_support += f.robot_support != im::SupportMode::Double ? 1 : 0;
    }
    writer.close();
  }
  Fnv1a trajectory;
  trajectory.add(im::test::readText(csv_path));
  out.trajectory_hash = trajectory.hex();
  out.report_hash = report.hex();
  return out;
}

/// golden/imitation_outputs.txt: "recording variant frames trajectory_hash report_hash" per line.
std::map<std::string, std::string> loadGolden(const std::string& path) {
  std::map<std::string, std::string> golden;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string recording, variant;
    fields >> recording >> variant;
    golden[recording + ' ' + variant] = line;
  }
  return golden;
}

}  // namespace

TEST(ImitationGolden, OutputsAreUnchanged) {
  const std::string golden_path =
      std::string(MOBIMO_SOURCE_DIR) + "/tests/imitation/golden/imitation_outputs.txt";
  const std::map<std::string, std::string> golden = loadGolden(golden_path);
  const char* update = std::getenv("MOBIMO_GOLDEN_UPDATE");  // write the table, compare nothing
  if (update == nullptr) {
    ASSERT_FALSE(golden.empty()) << golden_path << " is missing or empty";
  }
  std::vector<std::pair<std::string, im::MocapRecording>> recordings;
  recordings.emplace_back("one-leg-balance", im::test::oneLegBalance());
  std::size_t absent = 0;
  for (const char* name :
       {"test_mocap.mvnx", "Meri-020.mvnx", "test_mocap.bvh", "cmu_131_01_walk.bvh"}) {
    if (auto recording = im::test::sharedRecording(name))
      recordings.emplace_back(name, std::move(*recording));
    else
      ++absent;
  }
  const im::test::TempFile csv("trajectory.csv", "");
  std::ostringstream table;
  table << "# recording variant frames trajectory_hash report_hash "
           "(tests/imitation/test_golden_outputs.cpp)\n";
  std::size_t held = 0, single_support = 0, retried = 0;
  for (const auto& [name, recording] : recordings)
    for (const auto& [variant, params] : variants()) {
      const Outputs out = imitate(recording, params, csv.path());
      held += out.held;
      single_support += out.single_support;
      retried += out.retried;
      const std::string line = name + ' ' + variant + ' ' + std::to_string(out.frames) + ' ' +
                               out.trajectory_hash + ' ' + out.report_hash;
      table << line << '\n';
      const auto it = golden.find(name + ' ' + variant);
      if (update != nullptr)
        continue;
      else if (it == golden.end())
        ADD_FAILURE() << "no golden line for " << name << ' ' << variant << " (got: " << line
                      << ")";
      else
        EXPECT_EQ(it->second, line) << name << ' ' << variant;
    }
  // the cases pass through stepping, retries and holds (else the hashes would miss those paths;
  // without the shared recordings only single support is required)
  EXPECT_GT(single_support, 0u);
  if (absent == 0) {
    EXPECT_GT(retried, 0u);
    EXPECT_GT(held, 0u);
  }
  if (update != nullptr) std::ofstream(update) << table.str();
  if (absent > 0) std::cout << absent << " shared recordings absent: only their lines unchecked\n";
}
