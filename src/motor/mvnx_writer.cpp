// MVNX v4 writer.
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/motor/mvnx_writer.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace mobimo::motor {
namespace {

void writeVector(std::ofstream& out, const char* tag, const MvnxFramePoses& poses, bool positions) {
  out << "\t\t\t\t<" << tag << ">";
  char buffer[64];
  bool first = true;
  for (const SegmentPose& p : poses) {
    if (positions) {
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buffer, sizeof buffer, "%s%.6f", first ? "" : " ", p.position[i]);
        out << buffer;
        first = false;
      }
    } else {
      Eigen::Quaterniond q = p.orientation.normalized();
      if (q.w() < 0) q.coeffs() *= -1.0;
      const double v[4] = {q.w(), q.x(), q.y(), q.z()};
      for (double x : v) {
        std::snprintf(buffer, sizeof buffer, "%s%.6f", first ? "" : " ", x);
        out << buffer;
        first = false;
      }
    }
  }
  out << "</" << tag << ">\n";
}

void writeFrame(std::ofstream& out, const MvnxFramePoses& poses, const std::string& attributes,
                const std::vector<double>* joint_angles) {
  out << "\t\t\t<frame " << attributes << ">\n";
  writeVector(out, "orientation", poses, false);
  writeVector(out, "position", poses, true);
  if (joint_angles) {
    out << "\t\t\t\t<jointAngle>";
    char buffer[64];
    for (size_t i = 0; i < joint_angles->size(); ++i) {
      std::snprintf(buffer, sizeof buffer, "%s%.6f", i ? " " : "", (*joint_angles)[i]);
      out << buffer;
    }
    out << "</jointAngle>\n";
  }
  out << "\t\t\t</frame>\n";
}

}  // namespace

MvnxDocument mvnDocumentSkeleton(double frame_rate) {
  MvnxDocument d;
  d.frame_rate = frame_rate;
  d.segment_names = imitation::mvnSegmentNames();  // the 23 MVN segments, reader order
  d.segment_parents = {-1, 0,  1,  2, 3,  4,  5,  4, 7,  8,  9, 4,
                       11, 12, 13, 0, 15, 16, 17, 0, 19, 20, 21};
  d.joint_names = {"jL5S1",       "jL4L3",          "jL1T12",           "jT9T8",
                   "jT1C7",       "jC1Head",        "jRightT4Shoulder", "jRightShoulder",
                   "jRightElbow", "jRightWrist",    "jLeftT4Shoulder",  "jLeftShoulder",
                   "jLeftElbow",  "jLeftWrist",     "jRightHip",        "jRightKnee",
                   "jRightAnkle", "jRightBallFoot", "jLeftHip",         "jLeftKnee",
                   "jLeftAnkle",  "jLeftBallFoot"};
  return d;
}

void writeMvnx(const std::string& path, const MvnxDocument& d) {
  const size_t n = d.segment_names.size();
  if (n == 0 || d.segment_parents.size() != n || d.joint_names.size() + 1 != n)
    throw std::invalid_argument("writeMvnx: segment names, parents and joints do not match");
  if (!(d.frame_rate > 0.0)) throw std::invalid_argument("writeMvnx: frame_rate must be > 0");
  if ((!d.identity_pose.empty() && d.identity_pose.size() != n) ||
      (!d.tpose.empty() && d.tpose.size() != n))
    throw std::invalid_argument("writeMvnx: calibration frame has the wrong segment count");
  for (const auto& f : d.frames)
    if (f.size() != n) throw std::invalid_argument("writeMvnx: frame has the wrong segment count");
  if (!d.joint_angles_deg.empty() && d.joint_angles_deg.size() != d.frames.size())
    throw std::invalid_argument("writeMvnx: joint_angles_deg must be empty or one per frame");
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  const MvnxFramePoses& reference = !d.identity_pose.empty() ? d.identity_pose : d.tpose;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<mvnx xmlns=\"http://www.xsens.com/mvn/mvnx\" version=\"4\">\n"
      << "\t<mvn version=\"2019.0.0\" build=\"mobimo motor synth\"/>\n"
      << "\t<comment>" << d.comment << "</comment>\n"
      << "\t<subject label=\"" << d.label << "\" frameRate=\"" << d.frame_rate
      << "\" segmentCount=\"" << n << "\" configuration=\"" << d.configuration
      << "\" userScenario=\"singleLevel\">\n\t\t<comment></comment>\n\t\t<segments>\n";
  char buffer[128];
  for (size_t s = 0; s < n; ++s) {
    out << "\t\t\t<segment label=\"" << d.segment_names[s] << "\" id=\"" << s + 1
        << "\">\n\t\t\t\t<points>\n";
    // the segment's own joint at its origin, then the joints of its children
    if (s > 0)
      out << "\t\t\t\t\t<point label=\"" << d.joint_names[s - 1]
          << "\">\n\t\t\t\t\t\t<pos_b>0.000000 0.000000 0.000000</pos_b>\n\t\t\t\t\t</point>\n";
    for (size_t c = 1; c < n; ++c) {
      if (d.segment_parents[c] != static_cast<int>(s)) continue;
      Eigen::Vector3d offset = Eigen::Vector3d::Zero();
      if (!reference.empty())
        offset = reference[s].orientation.normalized().conjugate() *
                 (reference[c].position - reference[s].position);
      std::snprintf(buffer, sizeof buffer, "%.6f %.6f %.6f", offset.x(), offset.y(), offset.z());
      out << "\t\t\t\t\t<point label=\"" << d.joint_names[c - 1] << "\">\n\t\t\t\t\t\t<pos_b>"
          << buffer << "</pos_b>\n\t\t\t\t\t</point>\n";
    }
    out << "\t\t\t\t</points>\n\t\t\t</segment>\n";
  }
  out << "\t\t</segments>\n\t\t<joints>\n";
  for (size_t c = 1; c < n; ++c) {
    const auto p = static_cast<size_t>(d.segment_parents[c]);
    if (d.segment_parents[c] < 0 || p >= n)
      throw std::invalid_argument("writeMvnx: segment " + d.segment_names[c] + " has no parent");
    out << "\t\t\t<joint label=\"" << d.joint_names[c - 1] << "\">\n\t\t\t\t<connector1>"
        << d.segment_names[p] << "/" << d.joint_names[c - 1]
        << "</connector1>\n\t\t\t\t<connector2>" << d.segment_names[c] << "/"
        << d.joint_names[c - 1] << "</connector2>\n\t\t\t</joint>\n";
  }
  out << "\t\t</joints>\n\t\t<frames segmentCount=\"" << n << "\" jointCount=\"" << n - 1
      << "\">\n";
  if (!d.identity_pose.empty())
    writeFrame(out, d.identity_pose, "time=\"0\" tc=\"00:00:00:00\" ms=\"0\" type=\"identity\"",
               nullptr);
  if (!d.tpose.empty())
    writeFrame(out, d.tpose, "time=\"0\" tc=\"00:00:00:00\" ms=\"0\" type=\"tpose\"", nullptr);
  for (size_t i = 0; i < d.frames.size(); ++i) {
    const auto ms =
        static_cast<long long>(std::llround(1000.0 * static_cast<double>(i) / d.frame_rate));
    const std::string attributes = "time=\"" + std::to_string(ms) + "\" index=\"" +
                                   std::to_string(i) + "\" tc=\"00:00:00:00\" ms=\"" +
                                   std::to_string(ms) + "\" type=\"normal\"";
    writeFrame(out, d.frames[i], attributes,
               d.joint_angles_deg.empty() ? nullptr : &d.joint_angles_deg[i]);
  }
  out << "\t\t</frames>\n\t</subject>\n</mvnx>\n";
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace mobimo::motor
