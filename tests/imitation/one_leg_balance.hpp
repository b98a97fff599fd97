#pragma once
// The synthetic "balance on one leg" recording shared by the pipeline and physics replay tests.
#include <mobimo/imitation/mocap_frame.hpp>

#include <algorithm>
#include <cmath>

namespace mobimo::imitation::test {

// A synthetic MVN-like recording (23 MVN segments, identity orientations, Z-up): T-pose, then
// standing, a weight shift to the left, the right foot lifted for `hold` frames (arms moving),
// put down again. 30 Hz.
inline MocapRecording oneLegBalance(int hold = 90) {
  MocapRecording rec;
  MocapMetadata& m = rec.metadata;
  m.format = MocapFormat::Mvnx;
  m.source = "synthetic-one-leg";
  m.version = 4;
  m.frame_rate = 30.0;
  m.configuration = "FullBody";
  m.segment_names = mvnSegmentNames();
  m.segment_parents.assign(m.segment_names.size(), -1);
  assignMvnBodyParts(m);
  const auto set = [&](MocapFrame& f, const char* name, const Eigen::Vector3d& p) {
    f.segments[static_cast<size_t>(*m.segmentIndex(name))].position = p;
  };
  // body at pelvis (x, y): shoulders 0.5 m above the pelvis, hips 0.09 m to the sides
  const auto pose = [&](double pelvis_y, double lift, double arm) {
    MocapFrame f;
    f.segments.resize(m.segment_names.size());
    const Eigen::Vector3d pelvis(0.0, pelvis_y, 0.95);
    for (auto& s : f.segments) s.position = pelvis;
    set(f, "Pelvis", pelvis);
    set(f, "Head", pelvis + Eigen::Vector3d(0, 0, 0.7));
    set(f, "LeftUpperArm", pelvis + Eigen::Vector3d(0, 0.19, 0.5));
    set(f, "RightUpperArm", pelvis + Eigen::Vector3d(0, -0.19, 0.5));
    // arms: T-pose at arm = 0, hanging at arm = 1
    const double c = std::cos(arm * M_PI / 2), s = std::sin(arm * M_PI / 2);
    set(f, "LeftHand", pelvis + Eigen::Vector3d(0.05 * s, 0.19 + 0.55 * c, 0.5 - 0.55 * s));
    set(f, "RightHand", pelvis + Eigen::Vector3d(0.05 * s, -0.19 - 0.55 * c, 0.5 - 0.55 * s));
    set(f, "LeftUpperLeg", pelvis + Eigen::Vector3d(0, 0.09, 0));
    set(f, "RightUpperLeg", pelvis + Eigen::Vector3d(0, -0.09, 0));
    set(f, "LeftFoot", Eigen::Vector3d(0, 0.09, 0.08));
    set(f, "RightFoot", Eigen::Vector3d(0.0, -0.09, 0.08 + lift));
    // CoM: between pelvis and feet laterally
    f.center_of_mass = Eigen::Vector3d(0, pelvis_y, 1.0);
    return f;
  };
  MocapFrame tpose = pose(0.0, 0.0, 0.0);
  tpose.type = "tpose";
  m.calibration.push_back(tpose);
  int index = 0;
  const auto add = [&](MocapFrame f) {
    f.index = index;
    f.time = index / 30.0;
    ++index;
    rec.frames.push_back(std::move(f));
  };
  for (int i = 0; i < 20; ++i) add(pose(0.0, 0.0, std::min(1.0, i / 20.0) * 0.5));
  for (int i = 0; i < 20; ++i) add(pose(0.09 * i / 19.0, 0.0, 0.5));         // weight to the left
  for (int i = 0; i < 10; ++i) add(pose(0.09, 0.15 * (i + 1) / 10.0, 0.5));  // lift the right foot
  for (int i = 0; i < hold; ++i)
    add(pose(0.09, 0.15, 0.5 + 0.4 * std::sin(2 * M_PI * i / 45.0)));        // balance, arms moving
  for (int i = 0; i < 10; ++i) add(pose(0.09, 0.15 * (9 - i) / 10.0, 0.5));  // put it down
  for (int i = 0; i < 40; ++i) add(pose(0.09 * (1.0 - std::min(1.0, i / 19.0)), 0.0, 0.5));
  m.frame_count = static_cast<int64_t>(rec.frames.size());
  return rec;
}

}  // namespace mobimo::imitation::test
