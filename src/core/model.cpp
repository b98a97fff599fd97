// Model construction from URDF: urdfdom does the parsing, pugixml supplies file order and
// line numbers for messages, and the tree is folded into moving bodies here.
#include <mobimo/core/model.hpp>
#include <mobimo/core/urdf_check.hpp>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <pugixml.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

namespace mobimo::core {
namespace {

Transform toTransform(const urdf::Pose& pose) {
  double roll = 0, pitch = 0, yaw = 0;
  pose.rotation.getRPY(roll, pitch, yaw);
  return {rotationFromRpy(roll, pitch, yaw),
          Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z)};
}

// urdfdom reports problems through console_bridge's process-wide handler; collect them for the
// duration of one parse so the exception can say what went wrong. Parsing is serialized.
class UrdfMessageCapture : public console_bridge::OutputHandler {
 public:
  UrdfMessageCapture() { console_bridge::useOutputHandler(this); }
  ~UrdfMessageCapture() override { console_bridge::restorePreviousOutputHandler(); }
  UrdfMessageCapture(const UrdfMessageCapture&) = delete;
  UrdfMessageCapture& operator=(const UrdfMessageCapture&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

std::mutex& parseMutex() {
  static std::mutex mutex;  // guards console_bridge's global handler only
  return mutex;
}

// Line numbers of byte offsets by binary search over the newlines (linear overall, also for a
// file with 10^5 joints).
class LineIndex {
 public:
  explicit LineIndex(const std::string& text) {
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') newlines_.push_back(i);
  }
  int lineOf(std::ptrdiff_t offset) const {
    const auto at = static_cast<std::size_t>(std::max<std::ptrdiff_t>(offset, 0));
    return 1 + static_cast<int>(std::lower_bound(newlines_.begin(), newlines_.end(), at) -
                                newlines_.begin());
  }

 private:
  std::vector<std::size_t> newlines_;
};

struct XmlFacts {
  std::vector<std::string> joint_order;   // joint names in file order
  std::map<std::string, int> joint_line;  // for messages
};

// Attributes that hold numbers (one or several, space-separated) anywhere in a URDF, and whether
// their values are sizes (not negative).
struct NumericAttribute {
  std::string_view element, attribute;  // element "" = any element
  bool not_negative;
};
constexpr NumericAttribute kNumericAttributes[] = {
    {"", "xyz", false},
    {"", "rpy", false},
    {"limit", "lower", false},
    {"limit", "upper", false},
    {"limit", "effort", false},
    {"limit", "velocity", false},
    {"mass", "value", true},
    {"inertia", "ixx", false},
    {"inertia", "ixy", false},
    {"inertia", "ixz", false},
    {"inertia", "iyy", false},
    {"inertia", "iyz", false},
    {"inertia", "izz", false},
    {"box", "size", true},
    {"sphere", "radius", true},
    {"cylinder", "radius", true},
    {"cylinder", "length", true},
    {"capsule", "radius", true},
    {"capsule", "length", true},
    {"mesh", "scale", false},
    {"mimic", "multiplier", false},
    {"mimic", "offset", false},
    {"dynamics", "damping", false},
    {"dynamics", "friction", false},
};

// "" when `text` is one or more finite numbers (negative ones only when allowed), else the cause.
std::string numericProblem(std::string_view text, bool not_negative) {
  std::size_t at = 0;
  int count = 0;
  while (at < text.size()) {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    if (at == text.size()) break;
    std::size_t end = at;
    while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end]))) ++end;
    const std::string_view token = text.substr(at, end - at);
    const std::string_view digits = token.starts_with('+') ? token.substr(1) : token;
    double value = 0.0;
    const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (result.ec == std::errc::result_out_of_range)
      return "'" + std::string(token) + "' is out of the range of a double";
    if (result.ec != std::errc() || result.ptr != digits.data() + digits.size())
      return "'" + std::string(token) + "' is not a number";
    if (!std::isfinite(value)) return "'" + std::string(token) + "' is not finite";
    if (not_negative && value < 0.0) return "'" + std::string(token) + "' is negative";
    at = end;
    ++count;
  }
  return count == 0 ? "no number" : "";
}

XmlFacts readXmlFacts(const std::string& xml, const std::string& source) {
  const LineIndex lines(xml);
  const auto lineOf = [&](const std::string&, std::ptrdiff_t offset) {
    return lines.lineOf(offset);
  };
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_string(xml.c_str());
  if (!parsed)
    throw ModelError(source + ":" + std::to_string(lineOf(xml, parsed.offset)) +
                     ": malformed XML: " + parsed.description());
  const pugi::xml_node robot = doc.child("robot");
  if (!robot) throw ModelError(source + ": not a URDF: no <robot> element");
  // Walk every element without recursion: depth bound and numeric attributes.
  int depth = 0;
  for (pugi::xml_node node = doc.first_child(); node;) {
    if (node.type() == pugi::node_element) {
      if (depth + 1 > kMaxUrdfElementDepth)
        throw ModelError(source + ":" + std::to_string(lineOf(xml, node.offset_debug())) +
                         ": elements nested deeper than " + std::to_string(kMaxUrdfElementDepth) +
                         " levels");
      for (const pugi::xml_attribute& attribute : node.attributes())
        for (const NumericAttribute& numeric : kNumericAttributes)
          if (numeric.attribute == attribute.name() &&
              (numeric.element.empty() || numeric.element == node.name())) {
            const std::string problem = numericProblem(attribute.value(), numeric.not_negative);
            if (!problem.empty())
              throw ModelError(source + ":" + std::to_string(lineOf(xml, node.offset_debug())) +
                               ": <" + node.name() + " " + attribute.name() + "=...>: " + problem);
          }
    }
    if (node.first_child()) {
      node = node.first_child();
      ++depth;
      continue;
    }
    while (node && !node.next_sibling()) {
      node = node.parent();
      --depth;
    }
    if (node) node = node.next_sibling();
  }
  if (!robot.child("link")) throw ModelError(source + ": URDF has no <link>");
  XmlFacts facts;
  std::map<std::string, std::string> parent_of_link;         // child link -> parent link
  std::map<std::string, std::string> parent_of_joint_child;  // child link -> its joint
  for (const pugi::xml_node& joint : robot.children("joint")) {
    const int line = lineOf(xml, joint.offset_debug());
    const std::string name = joint.attribute("name").as_string();
    if (name.empty())
      throw ModelError(source + ":" + std::to_string(line) + ": joint without a name");
    for (const char* tag : {"parent", "child"})
      if (!joint.child(tag) || std::string(joint.child(tag).attribute("link").as_string()).empty())
        throw ModelError(source + ":" + std::to_string(line) + ": joint '" + name + "' has no <" +
                         tag + " link=...>");
    const std::string type = joint.attribute("type").as_string();
    if ((type == "revolute" || type == "prismatic") && !joint.child("limit"))
      throw ModelError(source + ":" + std::to_string(line) + ": " + type + " joint '" + name +
                       "' has no <limit>");
    facts.joint_order.push_back(name);
    facts.joint_line[name] = line;
    // a URDF is a tree: urdfdom leaks the links of a second parent instead of refusing it
    const std::string child = joint.child("child").attribute("link").as_string();
    if (const auto [at, added] = parent_of_joint_child.emplace(child, name); !added)
      throw ModelError(source + ":" + std::to_string(line) + ": link '" + child +
                       "' is the child of joints '" + at->second + "' and '" + name +
                       "' (a URDF is a tree)");
    parent_of_link.emplace(child, joint.child("parent").attribute("link").as_string());
  }
  // Chain depth: walk up from every link, memoized, so the whole check is linear.
  std::map<std::string, int> depth_of;
  for (const auto& [link, unused] : parent_of_link) {
    std::vector<std::string> path;
    std::string at = link;
    int base = 0;
    while (true) {
      if (const auto known = depth_of.find(at); known != depth_of.end()) {
        base = known->second;
        break;
      }
      const auto up = parent_of_link.find(at);
      if (up == parent_of_link.end()) break;
      path.push_back(at);
      if (path.size() > static_cast<std::size_t>(kMaxUrdfChainDepth))
        throw ModelError(source + ": link '" + link + "' is more than " +
                         std::to_string(kMaxUrdfChainDepth) +
                         " joints from the root (or the joints form a cycle)");
      at = up->second;
    }
    for (auto it = path.rbegin(); it != path.rend(); ++it) depth_of[*it] = ++base;
    if (base > kMaxUrdfChainDepth)
      throw ModelError(source + ": link '" + link + "' is more than " +
                       std::to_string(kMaxUrdfChainDepth) + " joints from the root");
  }
  return facts;
}

// Add inertia (mass, com, inertia about com, all in `in_body`) into a body.
void foldInertia(Body& body, double mass, const Eigen::Vector3d& com,
                 const Eigen::Matrix3d& inertia) {
  if (mass <= 0.0) return;
  const double total = body.mass + mass;
  const Eigen::Vector3d new_com = (body.mass * body.com + mass * com) / total;
  auto shifted = [&](double m, const Eigen::Matrix3d& i, const Eigen::Vector3d& c) {
    const Eigen::Vector3d d = c - new_com;  // parallel-axis theorem
    return Eigen::Matrix3d(i +
                           m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  body.inertia = shifted(body.mass, body.inertia, body.com) + shifted(mass, inertia, com);
  body.com = new_com;
  body.mass = total;
}

}  // namespace

void checkUrdfText(const std::string& xml, const std::string& source) {
  (void)readXmlFacts(xml, source);
}

std::optional<int> Model::findFrame(std::string_view link) const {
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name == link) return static_cast<int>(i);
  return std::nullopt;
}

int Model::frameIndex(std::string_view link) const {
  if (auto index = findFrame(link)) return *index;
  throw std::invalid_argument("robot '" + name + "' has no link '" + std::string(link) + "'");
}

std::optional<int> Model::findVariable(std::string_view joint) const {
  for (size_t i = 0; i < variable_names.size(); ++i)
    if (variable_names[i] == joint) return static_cast<int>(i);
  for (const Body& body : bodies)
    if (body.joint_name == joint && body.variable >= 0) return body.variable;
  return std::nullopt;
}

int Model::variableIndex(std::string_view joint) const {
  if (auto index = findVariable(joint)) return *index;
  throw std::invalid_argument("robot '" + name + "' has no moving joint '" + std::string(joint) +
                              "'");
}

bool Model::isAncestor(int ancestor, int body) const {
  for (int b = body; b >= 0; b = bodies[static_cast<size_t>(b)].parent)
    if (b == ancestor) return true;
  return false;
}

Eigen::VectorXd Model::neutralConfiguration() const {
  Eigen::VectorXd q(nq);
  for (int i = 0; i < nq; ++i) {
    const double lo = lower_limits[i], hi = upper_limits[i];
    q[i] = (std::isfinite(lo) && std::isfinite(hi)) ? 0.5 * (lo + hi) : 0.0;
  }
  return q;
}

Eigen::VectorXd Model::clampToLimits(const Eigen::VectorXd& q) const {
  if (q.size() != nq)
    throw std::invalid_argument("configuration has " + std::to_string(q.size()) +
                                " values, robot '" + name + "' has " + std::to_string(nq));
  return q.cwiseMax(lower_limits).cwiseMin(upper_limits);
}

Model buildModelFromUrdfFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ModelError(path + ": is a directory, not a robot description");
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot open the robot description");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buildModelFromUrdfString(buffer.str(), path);
}

Model buildModelFromUrdfString(const std::string& xml, const std::string& source) {
  const XmlFacts facts = readXmlFacts(xml, source);
  urdf::ModelInterfaceSharedPtr urdf;
  {
    const std::lock_guard<std::mutex> lock(parseMutex());
    UrdfMessageCapture capture;
    urdf = urdf::parseURDF(xml);
    if (!urdf)
      throw ModelError(source + ": invalid URDF: " +
                       (capture.messages.empty() ? "urdfdom rejected it" : capture.messages));
  }
  const auto where = [&](const std::string& joint) {
    const auto it = facts.joint_line.find(joint);
    return source + (it == facts.joint_line.end() ? "" : ":" + std::to_string(it->second));
  };

  Model model;
  model.name = urdf->getName();
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  if (!root) throw ModelError(source + ": URDF has no root link");

  // Independent variables in file order: every moving joint without <mimic>.
  std::map<std::string, int> variable_of;
  for (const std::string& name : facts.joint_order) {
    const urdf::JointConstSharedPtr joint = urdf->getJoint(name);
    if (!joint) continue;
    switch (joint->type) {
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
        throw ModelError(where(name) + ": joint '" + name +
                         "' is floating/planar; model it as prismatic and revolute joints");
      case urdf::Joint::UNKNOWN:
        throw ModelError(where(name) + ": joint '" + name + "' has an unknown type");
      case urdf::Joint::FIXED:
        continue;
      default:
        break;
    }
    if (joint->mimic) {
      model.mimic_joints.push_back(name);
      continue;
    }
    const int index = model.nq++;
    variable_of[name] = index;
    model.variable_names.push_back(name);
    const bool prismatic = joint->type == urdf::Joint::PRISMATIC;
    model.variable_types.push_back(prismatic ? JointType::Prismatic : JointType::Revolute);
  }
  model.lower_limits.resize(model.nq);
  model.upper_limits.resize(model.nq);
  model.velocity_limits.resize(model.nq);
  model.effort_limits.resize(model.nq);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < model.nq; ++i) {
    const urdf::JointConstSharedPtr joint =
        urdf->getJoint(model.variable_names[static_cast<size_t>(i)]);
    const bool continuous = joint->type == urdf::Joint::CONTINUOUS;
    const urdf::JointLimitsSharedPtr& limits = joint->limits;
    model.lower_limits[i] = continuous || !limits ? -kInf : limits->lower;
    model.upper_limits[i] = continuous || !limits ? kInf : limits->upper;
    if (model.lower_limits[i] > model.upper_limits[i])
      throw ModelError(where(joint->name) + ": joint '" + joint->name +
                       "' has lower > upper limit");
    model.velocity_limits[i] = limits ? limits->velocity : 0.0;
    model.effort_limits[i] = limits ? limits->effort : 0.0;
  }

  // Resolve mimic chains to (variable, multiplier, offset).
  struct Drive {
    int variable;
    double multiplier, offset;
  };
  std::function<Drive(const std::string&, int)> resolve = [&](const std::string& name,
                                                              int depth) -> Drive {
    if (depth > 64) throw ModelError(where(name) + ": mimic joints form a cycle at '" + name + "'");
    const auto it = variable_of.find(name);
    if (it != variable_of.end()) return {it->second, 1.0, 0.0};
    const urdf::JointConstSharedPtr joint = urdf->getJoint(name);
    if (!joint || !joint->mimic)
      throw ModelError(where(name) + ": mimic target '" + name + "' is not a moving joint");
    if (!urdf->getJoint(joint->mimic->joint_name))
      throw ModelError(where(name) + ": joint '" + name + "' mimics unknown joint '" +
                       joint->mimic->joint_name + "'");
    const Drive master = resolve(joint->mimic->joint_name, depth + 1);
    return {master.variable, joint->mimic->multiplier * master.multiplier,
            joint->mimic->multiplier * master.offset + joint->mimic->offset};
  };

  // Depth-first walk: fixed joints fold the child link into the current body.
  model.bodies.push_back(Body{});
  std::function<void(const urdf::LinkConstSharedPtr&, int, const Transform&, const std::string&)>
      visit = [&](const urdf::LinkConstSharedPtr& link, int body, const Transform& in_body,
                  const std::string& parent_joint) {
        model.frames.push_back(Frame{link->name, body, in_body, parent_joint});
        if (link->inertial) {
          const Transform inertial = in_body * toTransform(link->inertial->origin);
          Eigen::Matrix3d inertia;
          const auto& i = *link->inertial;
          inertia << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
          foldInertia(model.bodies[static_cast<size_t>(body)], i.mass, inertial.translation,
                      inertial.rotation * inertia * inertial.rotation.transpose());
          model.total_mass += i.mass;
        }
        for (const urdf::JointSharedPtr& joint : link->child_joints) {
          const urdf::LinkConstSharedPtr child = urdf->getLink(joint->child_link_name);
          const Transform origin = in_body * toTransform(joint->parent_to_joint_origin_transform);
          if (joint->type == urdf::Joint::FIXED) {
            visit(child, body, origin, joint->name);
            continue;
          }
          const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
          if (axis.norm() < 1e-9)
            throw ModelError(where(joint->name) + ": joint '" + joint->name + "' has a zero axis");
          const Eigen::Matrix3d align = rotationAligningZTo(axis);
          const Drive drive = resolve(joint->name, 0);
          Body moving;
          moving.joint_name = joint->name;
          moving.parent = body;
          moving.type =
              joint->type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
          moving.placement = {origin.rotation * align, origin.translation};
          moving.placement_shortcut = classifyRotation(moving.placement.rotation);
          moving.variable = drive.variable;
          moving.multiplier = drive.multiplier;
          moving.offset = drive.offset;
          model.bodies.push_back(moving);
          const int child_body = static_cast<int>(model.bodies.size()) - 1;
          visit(child, child_body, Transform{align.transpose(), Eigen::Vector3d::Zero()},
                joint->name);
        }
      };
  visit(root, 0, Transform::identity(), "");
  return model;
}

}  // namespace mobimo::core
