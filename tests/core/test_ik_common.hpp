#pragma once
// Shared helpers of the IK tests: the LWR arm (models/omnirob.urdf when present, else a URDF
// string built from design/facts/omnirob.md), the NAO right arm, seeded random configurations.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/model.hpp>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>

namespace mobimo::core::ik_test {

// LWR 4 from the table in facts/omnirob.md (joint origins in the parent frame, all axes z).
inline std::string lwrUrdf() {
  struct J {
    const char* xyz;
    const char* rpy;
    double lo, hi, v;
  };
  const J joints[7] = {{"0 0 0.1105", "0 0 0", -2.9670, 2.9670, 1.9634},
                       {"0 0 0.1915", "1.5707963267948966 0 0", -2.0943, 2.0943, 1.9634},
                       {"0 0.2085 0", "-1.5707963267948966 0 0", -2.9670, 2.9670, 1.9634},
                       {"0 0 0.1915", "-1.5707963267948966 0 0", -2.0943, 2.0943, 1.9634},
                       {"0 -0.2085 0", "1.5707963267948966 0 0", -2.9670, 2.9670, 3.1416},
                       {"0 0 0.1815", "1.5707963267948966 0 0", -2.0944, 2.0944, 1.9634},
                       {"0 0.057 0", "-1.5707963267948966 0 0", -2.9670, 2.9670, 1.9634}};
  std::ostringstream s;
  s << "<robot name=\"lwr\">\n";
  for (int i = 0; i <= 7; ++i) s << "  <link name=\"lwr_link_" << i << "\"/>\n";
  s << "  <link name=\"lwr_flange\"/>\n  <link name=\"tcp\"/>\n";
  for (int i = 0; i < 7; ++i) {
    s << "  <joint name=\"lwr_joint_" << i + 1 << "\" type=\"revolute\">\n"
      << "    <parent link=\"lwr_link_" << i << "\"/><child link=\"lwr_link_" << i + 1 << "\"/>\n"
      << "    <origin xyz=\"" << joints[i].xyz << "\" rpy=\"" << joints[i].rpy << "\"/>\n"
      << "    <axis xyz=\"0 0 1\"/>\n"
      << "    <limit lower=\"" << joints[i].lo << "\" upper=\"" << joints[i].hi
      << "\" effort=\"100\" velocity=\"" << joints[i].v << "\"/>\n  </joint>\n";
  }
  s << "  <joint name=\"lwr_flange_joint\" type=\"fixed\"><parent link=\"lwr_link_7\"/>"
       "<child link=\"lwr_flange\"/><origin xyz=\"0 0 0.0195\" rpy=\"0 0 0\"/></joint>\n"
       "  <joint name=\"tcp_joint\" type=\"fixed\"><parent link=\"lwr_flange\"/>"
       "<child link=\"tcp\"/><origin xyz=\"0 0 0.15\" rpy=\"0 0 0\"/></joint>\n</robot>\n";
  return s.str();
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A robot model, its URDF text (for the KDL peer) and one chain.
struct TestArm {
  std::string urdf;
  std::string source;  ///< file path or "inline"
  std::unique_ptr<Model> model;
  std::unique_ptr<Chain> chain;
};

inline TestArm loadLwr() {
  TestArm arm;
  const std::string path = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";
  if (std::filesystem::exists(path)) {
    arm.urdf = readFile(path);
    arm.source = path;
  } else {
    arm.urdf = lwrUrdf();
    arm.source = "inline LWR from facts/omnirob.md";
  }
  arm.model = std::make_unique<Model>(buildModelFromUrdfString(arm.urdf, arm.source));
  arm.chain = std::make_unique<Chain>(*arm.model, "lwr_link_0", "tcp");
  return arm;
}

/// NAO torso -> r_gripper, or nullopt when models/nao.urdf does not exist yet.
inline std::optional<TestArm> loadNaoRightArm() {
  const std::string path = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
  if (!std::filesystem::exists(path)) return std::nullopt;
  TestArm arm;
  arm.urdf = readFile(path);
  arm.source = path;
  arm.model = std::make_unique<Model>(buildModelFromUrdfString(arm.urdf, arm.source));
  arm.chain = std::make_unique<Chain>(*arm.model, "torso", "r_gripper");
  return arm;
}

/// Uniform configuration in the chain limits (dim dof).
inline Eigen::VectorXd randomConfiguration(const Chain& chain, std::mt19937_64& rng) {
  Eigen::VectorXd q(chain.dof());
  for (int j = 0; j < chain.dof(); ++j) {
    const double lo = std::isfinite(chain.lowerLimits()[j]) ? chain.lowerLimits()[j] : -3.14159;
    const double hi = std::isfinite(chain.upperLimits()[j]) ? chain.upperLimits()[j] : 3.14159;
    q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

}  // namespace mobimo::core::ik_test
