#pragma once
// Joint trajectories out of the imitation pipeline: CSV (header `time` then the URDF joint
// names, radians), JSON, and JSON datagrams over UDP for a robot bridge.
//
// Columns are every moving URDF joint of the model in body order, mimic joints included
// (value = multiplier * q[variable] + offset), so a bridge needs no knowledge of mimics.
#include <mobimo/core/model.hpp>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace mobimo::imitation {

/// URDF names of the moving joints of `model` (body order, mimic joints included).
std::vector<std::string> trajectoryJointNames(const core::Model& model);
/// Joint values (dim trajectoryJointNames(model).size()) of configuration q (dim model.nq).
void trajectoryJointValues(const core::Model& model, const Eigen::VectorXd& q,
                           std::vector<double>& values);

enum class TrajectoryFormat { Csv, Json };
/// Format from the file extension (.csv, .json; case-insensitive); throws ImitationError.
TrajectoryFormat trajectoryFormatFor(const std::string& path);

/// Writes a trajectory file frame by frame (JSON: {"joints": [...], "frames": [{"time", "q"}]}).
class TrajectoryWriter {
 public:
  /// Opens `path`; throws ImitationError when it cannot be written.
  TrajectoryWriter(const std::string& path, const core::Model& model);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  /// One row: time [s], configuration q (dim model.nq).
  void write(double time, const Eigen::VectorXd& q);
  /// Flushes and closes (also done by the destructor); throws ImitationError on a write error.
  void close();

 private:
  const core::Model& model_;
  std::string path_;
  TrajectoryFormat format_;
  std::ofstream out_;
  std::vector<double> values_;
  bool first_ = true;
  bool closed_ = false;
};

/// Sends one JSON datagram per frame: {"time": t, "frame": i, "joints": {"Name": value, ...}}.
class TrajectoryStreamer {
 public:
  /// `url` is udp://HOST:PORT (IPv4); throws ImitationError on a bad url or socket failure.
  TrajectoryStreamer(const std::string& url, const core::Model& model);
  ~TrajectoryStreamer();
  TrajectoryStreamer(const TrajectoryStreamer&) = delete;
  TrajectoryStreamer& operator=(const TrajectoryStreamer&) = delete;
  void send(double time, int64_t frame, const Eigen::VectorXd& q);
  std::uint64_t sent() const { return sent_; }

 private:
  const core::Model& model_;
  std::vector<std::string> names_;
  std::vector<double> values_;
  std::string buffer_;
  int fd_ = -1;
  std::uint64_t sent_ = 0;
};

}  // namespace mobimo::imitation
