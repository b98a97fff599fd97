// MuJoCo replay of a joint trajectory (physics_replay.hpp): MJCF from core::Model, position
// servos driven along the trajectory, torso tilt and height against the plan.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/physics_replay.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>

#ifdef MOBIMO_HAS_MUJOCO
#include <mujoco/mujoco.h>
#endif

namespace mobimo::imitation {

std::optional<ServoModel> servoModelFromName(const std::string& name) {
  if (name == "stiff") return ServoModel::Stiff;
  if (name == "soft") return ServoModel::Soft;
  return std::nullopt;
}

ServoParams ServoParams::of(ServoModel model) {
  ServoParams p;
  if (model == ServoModel::Soft) {
    p.kp_leg = 20.0;
    p.kp_other = 10.0;
    p.effort_limited = false;
    p.gravity_compensation = true;
  }
  return p;
}

ServoParams ServoParams::named(const std::string& name) {
  const std::optional<ServoModel> model = servoModelFromName(name);
  if (!model) throw ImitationError("servo model must be stiff or soft, got '" + name + "'");
  return of(*model);
}

JointTrajectory loadTrajectoryCsv(const std::string& path, const core::Model& model) {
  std::ifstream in(path);
  if (!in) throw ImitationError(path + ": cannot open trajectory");
  std::string line;
  std::size_t line_number = 0;
  const auto fail = [&](const std::string& reason) {
    throw ImitationError(path + ":" + std::to_string(line_number) + ": " + reason);
  };
  const auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream s(text);
    while (std::getline(s, cell, ',')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
      cells.push_back(cell);
    }
    return cells;
  };
  ++line_number;
  if (!std::getline(in, line)) fail("empty file (expected a header 'time,<joint>,...')");
  const std::vector<std::string> header = split(line);
  if (header.empty() || header[0] != "time") fail("the header must start with 'time'");
  // column of each body (moving joint); mimic joints are checked against their leader
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 1; c < header.size(); ++c)
    if (!column.emplace(header[c], c).second) fail("joint '" + header[c] + "' appears twice");
  std::vector<std::size_t> body_column(model.bodies.size(), 0);
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const auto it = column.find(model.bodies[b].joint_name);
    if (it == column.end())
      fail("no column for joint '" + model.bodies[b].joint_name + "' of " + model.name);
    body_column[b] = it->second;
  }
  JointTrajectory t;
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      fail(std::to_string(cells.size()) + " values, the header has " +
           std::to_string(header.size()));
    values.assign(cells.size(), 0.0);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& s = cells[c];
      const char* begin = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
      const auto r = std::from_chars(begin, s.data() + s.size(), values[c]);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(values[c]))
        fail("column " + std::to_string(c + 1) + " ('" + header[c] + "'): '" + s +
             "' is not a finite number");
    }
    if (!t.times.empty() && !(values[0] > t.times.back()))
      fail("time " + cells[0] + " does not increase");
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
    std::vector<bool> set(static_cast<std::size_t>(model.nq), false);
    for (std::size_t b = 1; b < model.bodies.size(); ++b) {
      const core::Body& body = model.bodies[b];
      const double value = (values[body_column[b]] - body.offset) / body.multiplier;
      const auto v = static_cast<std::size_t>(body.variable);
      if (!set[v]) {
        q[body.variable] = value;
        set[v] = true;
      } else if (std::abs(q[body.variable] - value) > 1e-6) {
        fail("joint '" + body.joint_name + "' disagrees with the joint it mimics");
      }
    }
    t.times.push_back(values[0]);
    t.q.push_back(std::move(q));
  }
  if (t.q.empty()) fail("no frames");
  return t;
}

namespace {

double tiltDeg(const Eigen::Matrix3d& rotation) {
  return std::acos(std::clamp(rotation(2, 2), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// Support from FK: a sole supports when the other lies on or above its plane (5 mm); both
// when they are coplanar within 5 mm and 3 degrees.
SupportMode supportByKinematics(const core::Transform& left, const core::Transform& right) {
  const double right_above_left = (right.translation - left.translation).dot(left.rotation.col(2));
  const double left_above_right = (left.translation - right.translation).dot(right.rotation.col(2));
  const bool parallel = left.rotation.col(2).dot(right.rotation.col(2)) > std::cos(0.05);
  if (parallel && std::abs(right_above_left) < 0.005) return SupportMode::Double;
  return right_above_left >= left_above_right ? SupportMode::Left : SupportMode::Right;
}

// Ground frame of the support soles in the root frame (origin between / at the support soles,
// z the mean sole normal, x the first sole's forward axis projected on the ground).
core::Transform groundFrame(const core::Transform& left, const core::Transform& right,
                            SupportMode support) {
  const core::Transform& first = support == SupportMode::Right ? right : left;
  const Eigen::Vector3d n = support == SupportMode::Double
                                ? (left.rotation.col(2) + right.rotation.col(2)).normalized()
                                : first.rotation.col(2);
  Eigen::Vector3d x = first.rotation.col(0);
  x = (x - x.dot(n) * n).normalized();
  core::Transform g;
  g.rotation.col(0) = x;
  g.rotation.col(1) = n.cross(x);
  g.rotation.col(2) = n;
  g.translation = support == SupportMode::Double ? 0.5 * (left.translation + right.translation)
                                                 : first.translation;
  return g;
}

#ifdef MOBIMO_HAS_MUJOCO
std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(12);
  s << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}
std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  std::ostringstream s;
  s.precision(12);
  s << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return s.str();
}

bool isLegJoint(const std::string& name) {
  return name.find("Hip") != std::string::npos || name.find("Knee") != std::string::npos ||
         name.find("Ankle") != std::string::npos;
}

std::string buildMjcf(const core::Model& model, const std::array<core::Sole, 2>& soles,
                      const core::Transform& world_root, const ServoParams& p) {
  std::vector<std::vector<int>> children(model.bodies.size());
  for (std::size_t b = 1; b < model.bodies.size(); ++b)
    children[static_cast<std::size_t>(model.bodies[b].parent)].push_back(static_cast<int>(b));
  std::ostringstream xml;
  xml.precision(12);
  xml << "<mujoco model=\"" << model.name << "\">\n"
      << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"true\"/>\n"
      << "  <option timestep=\"" << p.timestep << "\" gravity=\"0 0 -9.81\"/>\n"
      << "  <worldbody>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" contype=\"0\" conaffinity=\"1\""
         " friction=\"1 0.005 0.0001\"/>\n";
  const auto soleGeoms = [&](int body) {
    for (const core::Sole& sole : soles) {
      const core::Frame& frame = model.frames[static_cast<std::size_t>(sole.frame)];
      if (frame.body != body) continue;
      const double h = 0.005;  // half thickness; the box's bottom face is the sole plane
      const Eigen::Vector3d centre(0.5 * (sole.min_x + sole.max_x), 0.5 * (sole.min_y + sole.max_y),
                                   h);
      const Eigen::Vector3d half(0.5 * (sole.max_x - sole.min_x) + p.sole_margin,
                                 0.5 * (sole.max_y - sole.min_y) + p.sole_margin, h);
      xml << "<geom name=\"" << frame.name << "\" type=\"box\" size=\"" << vec(half) << "\" pos=\""
          << vec(frame.placement * centre) << "\" quat=\"" << quat(frame.placement.rotation)
          << "\" contype=\"1\" conaffinity=\"0\" friction=\"1 0.005 0.0001\"/>\n";
    }
  };
  const auto inertial = [&](const core::Body& b) {
    const double mass = std::max(b.mass, 1e-3);
    Eigen::Matrix3d i = b.inertia;
    if (b.mass < 1e-3 || i.diagonal().minCoeff() < 1e-7) i = Eigen::Matrix3d::Identity() * 1e-6;
    xml << "<inertial pos=\"" << vec(b.com) << "\" mass=\"" << mass << "\" fullinertia=\""
        << i(0, 0) << ' ' << i(1, 1) << ' ' << i(2, 2) << ' ' << i(0, 1) << ' ' << i(0, 2) << ' '
        << i(1, 2) << "\"/>\n";
  };
  const std::function<void(int)> body = [&](int index) {
    const core::Body& b = model.bodies[static_cast<std::size_t>(index)];
    const int var = b.variable;
    xml << "<body name=\"" << b.joint_name << "\" pos=\"" << vec(b.placement.translation)
        << "\" quat=\"" << quat(b.placement.rotation) << "\">\n";
    const double lo = model.lower_limits[var], hi = model.upper_limits[var];
    xml << "<joint name=\"" << b.joint_name << "\" type=\""
        << (b.type == core::JointType::Revolute ? "hinge" : "slide") << "\" axis=\"0 0 1\"";
    if (std::isfinite(lo) && std::isfinite(hi)) {
      const double a = b.multiplier * lo + b.offset, c = b.multiplier * hi + b.offset;
      xml << " limited=\"true\" range=\"" << std::min(a, c) << ' ' << std::max(a, c) << "\"";
    }
    xml << " damping=\"" << p.damping << "\" armature=\"" << p.armature << "\"/>\n";
    inertial(b);
    soleGeoms(index);
    for (const int c : children[static_cast<std::size_t>(index)]) body(c);
    xml << "</body>\n";
  };
  xml << "    <body name=\"root\" pos=\"" << vec(world_root.translation) << "\" quat=\""
      << quat(world_root.rotation) << "\">\n<freejoint name=\"root\"/>\n";
  inertial(model.bodies[0]);
  soleGeoms(0);
  for (const int c : children[0]) body(c);
  xml << "    </body>\n  </worldbody>\n  <actuator>\n";
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const std::string& name = model.bodies[b].joint_name;
    xml << "    <position name=\"" << name << "\" joint=\"" << name << "\" kp=\""
        << (isLegJoint(name) ? p.kp_leg : p.kp_other) << "\"";
    const double effort = model.effort_limits[model.bodies[b].variable];
    if (p.effort_limited && effort > 0.0)
      xml << " forcelimited=\"true\" forcerange=\"" << -effort << ' ' << effort << "\"";
    xml << "/>\n";
  }
  xml << "  </actuator>\n</mujoco>\n";
  return xml.str();
}

// mj_loadXML from a string through MuJoCo's virtual file system
struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};
using ModelPtr = std::unique_ptr<mjModel, decltype(&mj_deleteModel)>;
using DataPtr = std::unique_ptr<mjData, decltype(&mj_deleteData)>;

ModelPtr loadMjcf(const std::string& xml) {
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const char* name = "mobimo_replay.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw ImitationError("physics replay: MuJoCo's virtual file system is full");
  const int index = mj_findFileVFS(vfs.get(), name);
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[index]));
  char error[1000] = "";
  ModelPtr m(mj_loadXML(name, vfs.get(), error, sizeof(error)), &mj_deleteModel);
  if (!m) throw ImitationError(std::string("physics replay: MuJoCo rejected the model: ") + error);
  return m;
}
#endif

}  // namespace

nlohmann::json toJson(const ReplayResult& r) {
  return {{"frames", r.frames},
          {"fell", r.fell},
          {"fall_frame", r.fall_frame < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.fall_frame)},
          {"peak_tilt_deg", r.peak_tilt_deg},
          {"max_torso_drop_cm", r.max_torso_drop_cm},
          {"max_height_deviation_cm", r.max_height_deviation_cm},
          {"planned_peak_tilt_deg", r.planned_peak_tilt_deg},
          {"max_servo_error_rad", r.max_servo_error_rad},
          {"worst_joint", r.worst_joint},
          {"simulated_s", r.simulated_s}};
}

bool physicsReplayAvailable() {
#ifdef MOBIMO_HAS_MUJOCO
  return true;
#else
  return false;
#endif
}

ReplayResult replayTrajectory(const core::Model& model, const std::array<core::Sole, 2>& soles,
                              const JointTrajectory& t, const ReplayOptions& options,
                              const std::string& torso_frame) {
  if (t.q.empty()) throw ImitationError("physics replay: empty trajectory");
  if (t.times.size() != t.q.size() || (!t.support.empty() && t.support.size() != t.q.size()))
    throw ImitationError("physics replay: times, configurations and supports differ in length");
  for (const Eigen::VectorXd& q : t.q)
    if (q.size() != model.nq) throw ImitationError("physics replay: configuration of wrong size");
  const int torso = model.frameIndex(torso_frame);
  if (torso < 0)
    throw ImitationError("physics replay: " + model.name + " has no frame '" + torso_frame + "'");
#ifndef MOBIMO_HAS_MUJOCO
  (void)soles;
  (void)options;
  throw ImitationError("physics replay: mobimo was built without MuJoCo (libmujoco-dev)");
#else
  const ServoParams& p = options.servo;
  const core::Frame& torso_placement = model.frames[static_cast<std::size_t>(torso)];
  core::Data data(model);
  ReplayResult r;
  r.frames = t.q.size();
  // the planned torso height above each frame's support ground
  std::vector<double> planned_height(t.q.size());
  std::vector<core::Transform> grounds(t.q.size());
  for (std::size_t k = 0; k < t.q.size(); ++k) {
    core::forwardKinematics(model, data, t.q[k]);
    const core::Transform left = core::framePose(model, data, soles[0].frame);
    const core::Transform right = core::framePose(model, data, soles[1].frame);
    const SupportMode support = t.support.empty() ? supportByKinematics(left, right) : t.support[k];
    grounds[k] = groundFrame(left, right, support);
    const core::Transform torso_in_ground =
        grounds[k].inverse() * core::framePose(model, data, torso);
    planned_height[k] = torso_in_ground.translation.z();
    r.planned_peak_tilt_deg = std::max(r.planned_peak_tilt_deg, tiltDeg(torso_in_ground.rotation));
  }
  core::Transform world_root = grounds.front().inverse();
  world_root.translation.z() += 0.0005;  // soles 0.5 mm above the floor
  const ModelPtr m = loadMjcf(buildMjcf(model, soles, world_root, p));
  const DataPtr d(mj_makeData(m.get()), &mj_deleteData);
  // actuator i drives body i + 1 (same order); joint value = multiplier * q + offset
  std::vector<int> qadr(model.bodies.size(), -1), dofadr(model.bodies.size(), -1);
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const int j = mj_name2id(m.get(), mjOBJ_JOINT, model.bodies[b].joint_name.c_str());
    qadr[b] = m->jnt_qposadr[j];
    dofadr[b] = m->jnt_dofadr[j];
  }
  const auto targets = [&](const Eigen::VectorXd& q, double* ctrl) {
    for (std::size_t b = 1; b < model.bodies.size(); ++b) {
      const core::Body& body = model.bodies[b];
      ctrl[b - 1] = body.multiplier * q[body.variable] + body.offset;
    }
  };
  targets(t.q.front(), d->ctrl);
  for (std::size_t b = 1; b < model.bodies.size(); ++b) d->qpos[qadr[b]] = d->ctrl[b - 1];
  mj_forward(m.get(), d.get());
  const auto torsoPose = [&] {
    core::Transform root;
    root.translation = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3);  // body 1 = root
    root.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9);
    return root * torso_placement.placement;
  };
  std::vector<double> from(static_cast<std::size_t>(m->nu)), to(static_cast<std::size_t>(m->nu));
  const auto run = [&](double seconds, bool track) {
    const int steps = std::max(1, static_cast<int>(std::lround(seconds / m->opt.timestep)));
    for (int s = 0; s < steps; ++s) {
      const double a = (s + 1.0) / steps;
      for (int i = 0; i < m->nu; ++i)
        d->ctrl[i] =
            (1.0 - a) * from[static_cast<std::size_t>(i)] + a * to[static_cast<std::size_t>(i)];
      if (p.gravity_compensation)
        for (std::size_t b = 1; b < model.bodies.size(); ++b) {
          const int dof = dofadr[b];
          d->qfrc_applied[dof] = d->qfrc_bias[dof] - d->qfrc_constraint[dof];
        }
      mj_step(m.get(), d.get());
      r.peak_tilt_deg = std::max(r.peak_tilt_deg, tiltDeg(torsoPose().rotation));
      if (track)
        for (int i = 0; i < m->nu; ++i) {
          const double err = std::abs(d->qpos[qadr[static_cast<std::size_t>(i) + 1]] - d->ctrl[i]);
          if (err > r.max_servo_error_rad) {
            r.max_servo_error_rad = err;
            r.worst_joint = model.bodies[static_cast<std::size_t>(i) + 1].joint_name;
          }
        }
      r.simulated_s += m->opt.timestep;
    }
  };
  const auto down = [&] {
    return r.peak_tilt_deg >= options.fall_tilt_deg ||
           r.max_height_deviation_cm >= 100.0 * options.fall_height_m;
  };
  targets(t.q.front(), from.data());
  to = from;
  run(options.settle_s, false);
  for (std::size_t k = 1; k < t.q.size(); ++k) {
    from = to;
    targets(t.q[k], to.data());
    run(t.times[k] - t.times[k - 1], true);
    const double height = torsoPose().translation.z();
    r.max_height_deviation_cm =
        std::max(r.max_height_deviation_cm, 100.0 * std::abs(height - planned_height[k]));
    r.max_torso_drop_cm = std::max(r.max_torso_drop_cm, 100.0 * (planned_height[k] - height));
    if (r.fall_frame < 0 && down()) r.fall_frame = static_cast<int>(k);
  }
  from = to;
  run(options.hold_s, true);
  if (r.fall_frame < 0 && down()) r.fall_frame = static_cast<int>(t.q.size()) - 1;
  r.fell = r.fall_frame >= 0;
  return r;
#endif
}

}  // namespace mobimo::imitation
