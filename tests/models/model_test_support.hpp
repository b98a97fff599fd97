#pragma once
// Shared helpers of the model tests: file paths, KDL forward kinematics by joint name, and a
// small SRDF reader (pugixml). Deliberately independent of mobimo's own core library.
#include <urdf_parser/urdf_parser.h>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <pugixml.hpp>

#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mobimo_models_test {

inline std::string modelPath(const std::string& file) {
  return std::string(MOBIMO_SOURCE_DIR) + "/models/" + file;
}

inline urdf::ModelInterfaceSharedPtr loadUrdf(const std::string& file) {
  auto model = urdf::parseURDFFile(modelPath(file));
  if (!model) throw std::runtime_error("urdfdom cannot parse " + file);
  return model;
}

inline KDL::Tree loadTree(const std::string& file) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(modelPath(file), tree)) {
    throw std::runtime_error("kdl_parser cannot parse " + file);
  }
  return tree;
}

/// Joint positions by URDF joint name, turned into a KDL tree JntArray (missing joints are 0).
inline KDL::JntArray treeJoints(const KDL::Tree& tree,
                                const std::map<std::string, double>& by_name) {
  KDL::JntArray q(tree.getNrOfJoints());
  std::set<std::string> used;
  for (const auto& [name, element] : tree.getSegments()) {
    const KDL::Segment& segment = GetTreeElementSegment(element);
    (void)name;
    if (segment.getJoint().getType() == KDL::Joint::None) continue;
    auto it = by_name.find(segment.getJoint().getName());
    if (it != by_name.end()) {
      q(GetTreeElementQNr(element)) = it->second;
      used.insert(it->first);
    }
  }
  for (const auto& entry : by_name) {
    if (!used.count(entry.first)) throw std::runtime_error("no moving joint " + entry.first);
  }
  return q;
}

/// Pose of a link (KDL segment) in the tree root frame.
inline KDL::Frame linkPose(const KDL::Tree& tree, const KDL::JntArray& q, const std::string& link) {
  KDL::TreeFkSolverPos_recursive fk(tree);
  KDL::Frame frame;
  if (fk.JntToCart(q, frame, link) < 0) throw std::runtime_error("KDL FK failed for " + link);
  return frame;
}

struct SrdfPair {
  std::string link1, link2, reason;
};
struct SrdfChain {
  std::string name, base_link, tip_link;
};
struct SrdfSole {
  std::string link;
  double min_x = 0, max_x = 0, min_y = 0, max_y = 0;
};
struct Srdf {
  std::string robot_name;
  std::vector<SrdfChain> chains;
  std::vector<SrdfPair> disabled;
  std::vector<SrdfSole> soles;

  bool isDisabled(const std::string& a, const std::string& b) const {
    for (const auto& p : disabled) {
      if ((p.link1 == a && p.link2 == b) || (p.link1 == b && p.link2 == a)) return true;
    }
    return false;
  }
};

inline Srdf loadSrdf(const std::string& file) {
  pugi::xml_document doc;
  const auto result = doc.load_file(modelPath(file).c_str());
  if (!result)
    throw std::runtime_error("pugixml cannot parse " + file + ": " + result.description());
  Srdf srdf;
  const auto robot = doc.child("robot");
  srdf.robot_name = robot.attribute("name").as_string();
  for (const auto group : robot.children("group")) {
    for (const auto chain : group.children("chain")) {
      srdf.chains.push_back({group.attribute("name").as_string(),
                             chain.attribute("base_link").as_string(),
                             chain.attribute("tip_link").as_string()});
    }
  }
  for (const auto dc : robot.children("disable_collisions")) {
    srdf.disabled.push_back({dc.attribute("link1").as_string(), dc.attribute("link2").as_string(),
                             dc.attribute("reason").as_string()});
  }
  for (const auto sole : robot.children("sole")) {
    srdf.soles.push_back({sole.attribute("link").as_string(), sole.attribute("min_x").as_double(),
                          sole.attribute("max_x").as_double(), sole.attribute("min_y").as_double(),
                          sole.attribute("max_y").as_double()});
  }
  return srdf;
}

/// Moving (non-fixed) joint names in document order of the URDF file.
inline std::vector<std::string> movingJointsInFileOrder(const std::string& file) {
  pugi::xml_document doc;
  if (!doc.load_file(modelPath(file).c_str())) throw std::runtime_error("cannot read " + file);
  std::vector<std::string> names;
  for (const auto joint : doc.child("robot").children("joint")) {
    if (std::string(joint.attribute("type").as_string()) != "fixed") {
      names.emplace_back(joint.attribute("name").as_string());
    }
  }
  return names;
}

}  // namespace mobimo_models_test
