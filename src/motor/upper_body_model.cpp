// The 19-DOF upper-body model as a generated URDF (seed Section 3.2.1).
#include <mobimo/motor/upper_body_model.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace mobimo::motor {
namespace {

// axis of each joint for the left side: coordinate index and sign (see the header)
constexpr std::array<int, kUpperBodyDof> kAxisIndex = {0, 1, 0, 1, 0, 1, 0, 1,   // spine
                                                       0, 2,                     // c7
                                                       1, 0, 1,                  // shoulder
                                                       0, 2, 1,                  // elbow
                                                       2, 0, 1};                 // wrist
constexpr std::array<int, kUpperBodyDof> kAxisSign = {1,  1,  1, 1, 1, 1, 1, 1,  //
                                                      1,  -1,                    //
                                                      -1, 1,  1,                 //
                                                      -1, -1, 1,                 //
                                                      1,  -1, 1};
// first joint of each segment (the segment frame follows its last joint)
constexpr std::array<int, kBodySegmentCount> kFirstJoint = {-1, 0, 2, 4, 6, 8, 10, 13, 16};

}  // namespace

std::string_view sideName(Side side) {
  return side == Side::Left ? "left" : "right";
}

std::optional<Side> sideFromName(std::string_view name) {
  if (name == "left") return Side::Left;
  if (name == "right") return Side::Right;
  return std::nullopt;
}

const std::array<std::string, kUpperBodyDof>& upperBodyJointNames() {
  static const std::array<std::string, kUpperBodyDof> names = {
      "spine1_roll",    "spine1_pitch",  "spine2_roll",   "spine2_pitch", "spine3_roll",
      "spine3_pitch",   "spine4_roll",   "spine4_pitch",  "c7_roll",      "c7_yaw",
      "shoulder_pitch", "shoulder_roll", "upperarm_roll", "elbow_yaw",    "elbow_pitch",
      "forearm_roll",   "wrist_yaw",     "wrist_pitch",   "wrist_roll"};
  return names;
}

const std::array<double, kUpperBodyDof>& upperBodyLowerLimits() {
  static const std::array<double, kUpperBodyDof> lower = {
      -0.45, -0.45, -0.45, -0.45, -0.45, -0.45, -0.45, -0.45,  // spine
      -0.6,  -0.9,                                             // c7
      -1.3,  -3.0,  -2.0,                                      // shoulder, upper arm
      -0.3,  -0.8,  -2.2,                                      // elbow, forearm
      -0.7,  -1.4,  -0.7};                                     // wrist
  return lower;
}

const std::array<double, kUpperBodyDof>& upperBodyUpperLimits() {
  static const std::array<double, kUpperBodyDof> upper = {0.45, 0.7, 0.45, 0.7,
                                                          0.45, 0.7, 0.45, 0.7,  //
                                                          0.9,  0.7,             //
                                                          3.1,  0.6, 2.0,        //
                                                          2.7,  0.8, 2.2,        //
                                                          0.7,  1.4, 0.7};
  return upper;
}

std::string mvnSegmentName(BodySegment segment, Side side) {
  const std::string prefix = side == Side::Left ? "Left" : "Right";
  switch (segment) {
    case BodySegment::Pelvis:
      return "Pelvis";
    case BodySegment::L5:
      return "L5";
    case BodySegment::L3:
      return "L3";
    case BodySegment::T12:
      return "T12";
    case BodySegment::T8:
      return "T8";
    case BodySegment::Shoulder:
      return prefix + "Shoulder";
    case BodySegment::UpperArm:
      return prefix + "UpperArm";
    case BodySegment::ForeArm:
      return prefix + "ForeArm";
    case BodySegment::Hand:
      return prefix + "Hand";
  }
  return "";
}

BodyDimensions BodyDimensions::standard(Side side) {
  const double y = side == Side::Left ? 1.0 : -1.0;
  BodyDimensions d;
  d.offsets[0] = Eigen::Vector3d::Zero();
  d.offsets[1] = {-0.00022, 0.0, 0.11496};       // jL5S1 in Pelvis
  d.offsets[2] = {0.0004, 0.0, 0.093251};        // jL4L3 in L5
  d.offsets[3] = {0.0, 0.0, 0.08424};            // jL1T12 in L3
  d.offsets[4] = {0.0, 0.0, 0.08424};            // jT9T8 in T12
  d.offsets[5] = {0.0, y * 0.028213, 0.067322};  // jT4Shoulder in T8
  d.offsets[6] = {0.0, y * 0.138243, 0.0};       // jShoulder in Shoulder
  d.offsets[7] = {0.0, y * 0.263697, 0.0};       // jElbow in UpperArm
  d.offsets[8] = {0.00009, y * 0.217663, 0.0};   // jWrist in ForeArm
  d.hand_length = 0.08;
  return d;
}

BodyDimensions BodyDimensions::scaled(double factor) const {
  if (!(factor > 0.0)) throw std::invalid_argument("BodyDimensions::scaled: factor must be > 0");
  BodyDimensions d = *this;
  for (auto& offset : d.offsets) offset *= factor;
  d.hand_length *= factor;
  return d;
}

std::string upperBodyUrdf(const BodyDimensions& dimensions, Side side) {
  if (!(dimensions.hand_length > 0.0))
    throw std::invalid_argument("upperBodyUrdf: hand_length must be > 0");
  for (int s = 1; s < kBodySegmentCount; ++s)
    if (!(dimensions.offsets[static_cast<size_t>(s)].norm() > 1e-6) ||
        !dimensions.offsets[static_cast<size_t>(s)].allFinite())
      throw std::invalid_argument("upperBodyUrdf: segment " +
                                  mvnSegmentName(static_cast<BodySegment>(s), side) +
                                  " has a zero or invalid offset");
  const auto& names = upperBodyJointNames();
  const double mirror = side == Side::Left ? 1.0 : -1.0;
  std::ostringstream out;
  out << std::setprecision(9);
  out << "<?xml version=\"1.0\"?>\n<robot name=\"upper_body_" << sideName(side) << "\">\n";
  out << "  <link name=\"hip\"/>\n";
  std::string parent = "hip";
  for (int j = 0; j < kUpperBodyDof; ++j) {
    const auto ju = static_cast<size_t>(j);
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    for (int s = 1; s < kBodySegmentCount; ++s)
      if (kFirstJoint[static_cast<size_t>(s)] == j)
        origin = dimensions.offsets[static_cast<size_t>(s)];
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    axis[kAxisIndex[ju]] = kAxisSign[ju];
    // mirror the arm through the sagittal plane: x and z axes flip for the right side
    if (j >= kSpineDof && kAxisIndex[ju] != 1) axis *= mirror;
    const std::string child = names[ju] + "_link";
    out << "  <link name=\"" << child << "\"/>\n";
    out << "  <joint name=\"" << names[ju] << "\" type=\"revolute\">\n"
        << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << child << "\"/>\n"
        << "    <origin xyz=\"" << origin.x() << " " << origin.y() << " " << origin.z()
        << "\" rpy=\"0 0 0\"/>\n"
        << "    <axis xyz=\"" << axis.x() << " " << axis.y() << " " << axis.z() << "\"/>\n"
        << "    <limit lower=\"" << upperBodyLowerLimits()[ju] << "\" upper=\""
        << upperBodyUpperLimits()[ju] << "\" effort=\"100\" velocity=\"10\"/>\n"
        << "  </joint>\n";
    parent = child;
  }
  const std::string tip = std::string(sideName(side)) + "_hand_tip";
  out << "  <link name=\"" << tip << "\"/>\n"
      << "  <joint name=\"hand_tip_fixed\" type=\"fixed\">\n    <parent link=\"" << parent
      << "\"/>\n    <child link=\"" << tip << "\"/>\n    <origin xyz=\"0 "
      << mirror * dimensions.hand_length << " 0\" rpy=\"0 0 0\"/>\n  </joint>\n";
  out << "</robot>\n";
  return out.str();
}

UpperBodyModel buildUpperBodyModel(const BodyDimensions& dimensions, Side side) {
  std::string urdf = upperBodyUrdf(dimensions, side);
  core::Model model = core::buildModelFromUrdfString(urdf, "upper_body_model");
  core::Chain chain(model, "hip", std::string(sideName(side)) + "_hand_tip");
  if (chain.dof() != kUpperBodyDof || static_cast<int>(chain.elements().size()) != kUpperBodyDof)
    throw std::logic_error("buildUpperBodyModel: chain does not have 19 joints");
  UpperBodyModel result{side, dimensions, std::move(urdf), std::move(model), std::move(chain), {},
                        {},   {}};
  const auto& names = upperBodyJointNames();
  for (int j = 0; j < kUpperBodyDof; ++j)
    if (result.chain.jointNames()[static_cast<size_t>(j)] != names[static_cast<size_t>(j)])
      throw std::logic_error("buildUpperBodyModel: unexpected chain order");
  result.segment_element[0] = -1;
  for (int s = 1; s < kBodySegmentCount; ++s) {
    const int next =
        s + 1 < kBodySegmentCount ? kFirstJoint[static_cast<size_t>(s + 1)] : kUpperBodyDof;
    result.segment_element[static_cast<size_t>(s)] = next - 1;
  }
  {  // at q = 0 every segment frame is parallel to the hip frame
    core::ChainData data(result.chain);
    core::chainForwardKinematics(result.chain, data, Eigen::VectorXd::Zero(kUpperBodyDof));
    result.segment_alignment[0] = Eigen::Matrix3d::Identity();
    for (int s = 1; s < kBodySegmentCount; ++s)
      result.segment_alignment[static_cast<size_t>(s)] =
          data.element_poses[static_cast<size_t>(result.segment_element[static_cast<size_t>(s)])]
              .rotation.transpose();
  }
  const double mirror = side == Side::Left ? 1.0 : -1.0;
  for (int j = 0; j < kUpperBodyDof; ++j) {
    const auto ju = static_cast<size_t>(j);
    result.axis_index[ju] = kAxisIndex[ju];
    const bool flip = j >= kSpineDof && kAxisIndex[ju] != 1 && mirror < 0;
    result.axis_sign[ju] = flip ? -kAxisSign[ju] : kAxisSign[ju];
  }
  return result;
}

}  // namespace mobimo::motor
