#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

namespace mobimo::imitation {
namespace {

void appendNumber(std::string& out, double value) {
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof(buffer), "%.9g", value);
  out.append(buffer, static_cast<size_t>(n));
}

}  // namespace

std::vector<std::string> trajectoryJointNames(const core::Model& model) {
  std::vector<std::string> names;
  for (size_t b = 1; b < model.bodies.size(); ++b) names.push_back(model.bodies[b].joint_name);
  return names;
}

void trajectoryJointValues(const core::Model& model, const Eigen::VectorXd& q,
                           std::vector<double>& values) {
  values.resize(model.bodies.size() - 1);
  for (size_t b = 1; b < model.bodies.size(); ++b) {
    const core::Body& body = model.bodies[b];
    values[b - 1] = body.multiplier * q[body.variable] + body.offset;
  }
}

TrajectoryFormat trajectoryFormatFor(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".csv") return TrajectoryFormat::Csv;
  if (ext == ".json") return TrajectoryFormat::Json;
  throw ImitationError(path + ": unknown trajectory format '" + ext + "' (expected .csv or .json)");
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const core::Model& model)
    : model_(model), path_(path), format_(trajectoryFormatFor(path)), out_(path) {
  if (!out_) throw ImitationError(path + ": cannot write trajectory");
  const std::vector<std::string> names = trajectoryJointNames(model);
  if (format_ == TrajectoryFormat::Csv) {
    out_ << "time";
    for (const std::string& name : names) out_ << ',' << name;
    out_ << '\n';
  } else {
    out_ << "{\"joints\": [";
    for (size_t i = 0; i < names.size(); ++i) out_ << (i ? ", " : "") << '"' << names[i] << '"';
    out_ << "],\n \"frames\": [";
  }
}

TrajectoryWriter::~TrajectoryWriter() {
  try {
    close();
  } catch (...) {
  }
}

void TrajectoryWriter::write(double time, const Eigen::VectorXd& q) {
  trajectoryJointValues(model_, q, values_);
  std::string line;
  if (format_ == TrajectoryFormat::Csv) {
    appendNumber(line, time);
    for (const double v : values_) {
      line += ',';
      appendNumber(line, v);
    }
    line += '\n';
  } else {
    line += first_ ? "\n  {\"time\": " : ",\n  {\"time\": ";
    appendNumber(line, time);
    line += ", \"q\": [";
    for (size_t i = 0; i < values_.size(); ++i) {
      if (i) line += ", ";
      appendNumber(line, values_[i]);
    }
    line += "]}";
  }
  first_ = false;
  out_ << line;
}

void TrajectoryWriter::close() {
  if (closed_) return;
  closed_ = true;
  if (format_ == TrajectoryFormat::Json) out_ << "\n]}\n";
  out_.close();
  if (!out_) throw ImitationError(path_ + ": error writing trajectory");
}

TrajectoryStreamer::TrajectoryStreamer(const std::string& url, const core::Model& model)
    : model_(model), names_(trajectoryJointNames(model)) {
  const std::string prefix = "udp://";
  if (url.rfind(prefix, 0) != 0)
    throw ImitationError("--stream '" + url + "': expected udp://HOST:PORT");
  const std::string rest = url.substr(prefix.size());
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos)
    throw ImitationError("--stream '" + url + "': expected udp://HOST:PORT");
  const std::string host = rest.substr(0, colon);
  int port = 0;
  try {
    port = std::stoi(rest.substr(colon + 1));
  } catch (...) {
    port = 0;
  }
  sockaddr_in address{};
  address.sin_family = AF_INET;
  if (port <= 0 || port > 65535 || inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1)
    throw ImitationError("--stream '" + url + "': expected an IPv4 address and a port");
  address.sin_port = htons(static_cast<uint16_t>(port));
  fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) throw ImitationError("--stream '" + url + "': cannot open a UDP socket");
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw ImitationError("--stream '" + url + "': cannot connect the UDP socket");
  }
  buffer_.reserve(4096);
}

TrajectoryStreamer::~TrajectoryStreamer() {
  if (fd_ >= 0) ::close(fd_);
}

void TrajectoryStreamer::send(double time, int64_t frame, const Eigen::VectorXd& q) {
  trajectoryJointValues(model_, q, values_);
  buffer_.clear();
  buffer_ += "{\"time\": ";
  appendNumber(buffer_, time);
  buffer_ += ", \"frame\": " + std::to_string(frame) + ", \"joints\": {";
  for (size_t i = 0; i < names_.size(); ++i) {
    if (i) buffer_ += ", ";
    buffer_ += '"';
    buffer_ += names_[i];
    buffer_ += "\": ";
    appendNumber(buffer_, values_[i]);
  }
  buffer_ += "}}";
  // a lost datagram is not an error for a real-time stream (the next frame supersedes it)
  if (::send(fd_, buffer_.data(), buffer_.size(), 0) >= 0) ++sent_;
}

}  // namespace mobimo::imitation
