// MVNX v3/v4 streaming reader (see mvnx_reader.hpp).
#include <mobimo/imitation/frame_check.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>

#include "mocap_xml_pull.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

namespace mobimo::imitation {
namespace {

using detail::XmlPull;

std::optional<double> toNumber(std::optional<std::string_view> text) {
  if (!text) return std::nullopt;
  double value = 0.0;
  const auto result = std::from_chars(text->data(), text->data() + text->size(), value);
  if (result.ec != std::errc() || result.ptr != text->data() + text->size()) return std::nullopt;
  return value;
}

// Per-frame numeric elements the reader does not use but still checks for finite numbers.
bool isCheckedOnlyElement(std::string_view name) {
  static constexpr std::string_view kNames[] = {"velocity",
                                                "acceleration",
                                                "angularVelocity",
                                                "angularAcceleration",
                                                "sensorFreeAcceleration",
                                                "sensorMagneticField",
                                                "sensorOrientation"};
  for (const std::string_view n : kNames)
    if (n == name) return true;
  return false;
}

std::string shortNumber(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

std::string segmentOfConnector(const std::string& connector) {
  const std::size_t slash = connector.find('/');
  std::string segment = connector.substr(0, slash);
  while (!segment.empty() && (segment.front() == ' ' || segment.front() == '\t' ||
                              segment.front() == '\n' || segment.front() == '\r'))
    segment.erase(segment.begin());
  return segment;
}

}  // namespace

struct MvnxReader::Impl {
  Impl(const std::string& path, const MvnxOptions& opts)
      : options(opts), xml(path, opts.buffer_bytes) {}

  MvnxOptions options;
  XmlPull xml;
  MocapMetadata metadata;
  // footContactDefinition: which of the four flags each value of `footContacts` is
  std::vector<int> contact_slots;  // 0 left heel, 1 left toe, 2 right heel, 3 right toe, -1
  bool pending_normal = false;     // the start tag of the next normal frame has been read
  bool finished = false;
  std::string text;
  std::vector<double> values;
  std::string bad;

  void readHeader();
  void readFrame(MocapFrame& frame);
  std::string frameLabel(const MocapFrame& frame) const {
    return frame.type == "normal" ? "frame " + std::to_string(frame.index)
                                  : "'" + frame.type + "' frame";
  }
  void readValues(const MocapFrame& frame, std::string_view element, std::size_t line) {
    xml.readText(text);
    if (!detail::parseNumbers(text, values, bad))
      xml.fail(line, frameLabel(frame) + ": " + std::string(element) + " value '" + bad +
                         "' is not a number");
    for (std::size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i]))
        xml.fail(line, frameLabel(frame) + ": " + std::string(element) + " value " +
                           std::to_string(i + 1) + " is not finite ('" + std::to_string(values[i]) +
                           "')");
  }
  void expectCount(const MocapFrame& frame, std::size_t line, std::string_view what,
                   std::size_t per_item, std::size_t items) {
    if (values.size() == per_item * items) return;
    if (values.size() % per_item == 0)
      xml.fail(line, frameLabel(frame) + " has " + std::to_string(values.size() / per_item) + " " +
                         std::string(what) + ", expected " + std::to_string(items));
    xml.fail(line, frameLabel(frame) + " has " + std::to_string(values.size()) + " values in " +
                       std::string(what) + ", expected " + std::to_string(per_item * items) + " (" +
                       std::to_string(items) + " x " + std::to_string(per_item) + ")");
  }
};

void MvnxReader::Impl::readHeader() {
  metadata.format = MocapFormat::Mvnx;
  metadata.source = xml.path();
  bool in_segments = false;
  bool seen_root = false;
  bool have_frames = false;
  std::vector<std::string> sensors;
  std::string connector;
  std::vector<std::pair<std::string, std::string>> joint_links;  // parent, child segment
  std::optional<double> declared_segments;
  for (;;) {
    const XmlPull::Event event = xml.next();
    if (event == XmlPull::Event::Eof) {
      if (!seen_root) xml.fail(xml.line(), "not an MVNX file (no <mvnx> element)");
      xml.fail(xml.line(), "truncated file: end of file before </mvnx>");
    }
    const std::string_view name = xml.name();
    if (event == XmlPull::Event::End) {
      if (name == "segments") in_segments = false;
      if (name == "mvnx") {
        finished = true;
        break;
      }
      continue;
    }
    if (!seen_root) {
      if (name != "mvnx")
        xml.fail(xml.line(), "not an MVNX file (root element <" + std::string(name) + ">)");
      seen_root = true;
      const double version = toNumber(xml.attribute("version")).value_or(0);
      if (!(version >= 0.0 && version <= 1000.0))  // also keeps the conversion defined
        xml.fail(xml.line(), "<mvnx> version '" + std::string(*xml.attribute("version")) +
                                 "' is not a version number");
      metadata.version = static_cast<int>(version);
      continue;
    }
    if (name == "subject") {
      const std::optional<double> rate = toNumber(xml.attribute("frameRate"));
      if (!rate || !(*rate > 0.0) || !(*rate <= 1.0e6))
        xml.fail(xml.line(), "<subject> has no valid frameRate (0 < rate <= 1e6 Hz)");
      metadata.frame_rate = *rate;
      declared_segments = toNumber(xml.attribute("segmentCount"));
      metadata.configuration = xml.attributeDecoded("configuration").value_or("");
    } else if (name == "segments") {
      in_segments = !xml.selfClosing();
    } else if (name == "segment" && in_segments) {
      const std::optional<std::string> label = xml.attributeDecoded("label");
      if (!label) xml.fail(xml.line(), "<segment> without label");
      metadata.segment_names.push_back(*label);
    } else if (name == "sensor") {
      sensors.push_back(xml.attributeDecoded("label").value_or(""));
    } else if (name == "joint") {
      metadata.joint_names.push_back(xml.attributeDecoded("label").value_or(""));
      joint_links.emplace_back();
    } else if ((name == "connector1" || name == "connector2") && !joint_links.empty() &&
               !xml.selfClosing()) {
      const bool parent = name == "connector1";
      xml.readText(connector);
      (parent ? joint_links.back().first : joint_links.back().second) =
          segmentOfConnector(connector);
    } else if (name == "contactDefinition") {
      const std::string label = xml.attributeDecoded("label").value_or("");
      const int slot = label == "LeftFoot_Heel"    ? 0
                       : label == "LeftFoot_Toe"   ? 1
                       : label == "RightFoot_Heel" ? 2
                       : label == "RightFoot_Toe"  ? 3
                                                   : -1;
      contact_slots.push_back(slot);
    } else if (name == "frames") {
      have_frames = true;
      if (metadata.segment_names.empty())
        xml.fail(xml.line(), "<frames> before any <segment> definition");
      const std::optional<double> count = toNumber(xml.attribute("segmentCount"));
      if (count && static_cast<std::size_t>(*count) != metadata.segment_names.size())
        xml.fail(xml.line(), "<frames segmentCount=\"" + std::to_string(int(*count)) + "\"> but " +
                                 std::to_string(metadata.segment_names.size()) +
                                 " segments are defined");
    } else if (name == "frame") {
      if (!have_frames) xml.fail(xml.line(), "<frame> outside <frames>");
      if (xml.selfClosing()) continue;
      if (xml.attribute("type").value_or("normal") == "normal") {
        pending_normal = true;
        break;
      }
      MocapFrame calibration;
      readFrame(calibration);
      metadata.calibration.push_back(std::move(calibration));
    }
  }
  if (declared_segments && !metadata.segment_names.empty() &&
      *declared_segments != static_cast<double>(metadata.segment_names.size()))
    throw MocapError(xml.path() +
                     ": subject declares segmentCount=" + shortNumber(*declared_segments) +
                     " but defines " + std::to_string(metadata.segment_names.size()) + " segments");
  metadata.segment_parents.assign(metadata.segment_names.size(), -1);
  for (const auto& [parent, child] : joint_links) {
    const std::optional<int> p = metadata.segmentIndex(parent);
    const std::optional<int> c = metadata.segmentIndex(child);
    if (p && c) metadata.segment_parents[static_cast<std::size_t>(*c)] = *p;
  }
  if (metadata.configuration.empty() && !sensors.empty()) {
    // v3 files have no configuration attribute: a suit without leg sensors is upper body
    const bool legs = std::find(sensors.begin(), sensors.end(), "RightUpperLeg") != sensors.end();
    metadata.configuration = legs ? "FullBody" : "UpperBody";
  }
  assignMvnBodyParts(metadata);
}

void MvnxReader::Impl::readFrame(MocapFrame& frame) {
  const std::size_t frame_line = xml.line();
  frame.type.assign(xml.attribute("type").value_or("normal"));
  const std::optional<double> index = toNumber(xml.attribute("index"));
  const std::optional<double> time_ms = toNumber(xml.attribute("time"));
  if (index && !(std::abs(*index) <= 9.0e15 && *index == std::floor(*index)))
    xml.fail(frame_line, "frame index '" + std::string(*xml.attribute("index")) +
                             "' is not an integer of at most 9e15");
  if (time_ms && !(std::abs(*time_ms) <= 1.0e15))
    xml.fail(frame_line, "frame time '" + std::string(*xml.attribute("time")) +
                             "' is not a finite time of at most 1e15 ms");
  frame.index = index ? static_cast<int64_t>(*index) : 0;
  if (frame.type != "normal")
    frame.time = 0.0;
  else if (index)
    frame.time = static_cast<double>(frame.index) / metadata.frame_rate;
  else
    frame.time = time_ms.value_or(0.0) / 1000.0;
  const std::size_t nseg = metadata.segment_names.size();
  frame.segments.resize(nseg);
  frame.joint_angles.clear();
  frame.center_of_mass.reset();
  frame.foot_contacts.reset();
  bool have_orientation = false;
  bool have_position = false;
  for (;;) {
    const XmlPull::Event event = xml.next();
    if (event == XmlPull::Event::Eof)
      xml.fail(frame_line, "truncated file: " + frameLabel(frame) + " is not closed");
    const std::string_view name = xml.name();
    if (event == XmlPull::Event::End) {
      if (name == "frame") break;
      if (name == "frames" || name == "subject" || name == "mvnx")
        xml.fail(xml.line(),
                 frameLabel(frame) + " is not closed before </" + std::string(name) + ">");
      continue;
    }
    if (xml.selfClosing()) continue;
    const std::size_t line = xml.line();
    if (name == "frame") xml.fail(line, frameLabel(frame) + " is not closed before a new <frame>");
    if (name == "orientation") {
      readValues(frame, name, line);
      expectCount(frame, line, "segment orientations", 4, nseg);
      for (std::size_t s = 0; s < nseg; ++s) {
        Eigen::Quaterniond q(values[4 * s], values[4 * s + 1], values[4 * s + 2],
                             values[4 * s + 3]);
        const double norm = q.norm();
        if (std::abs(norm - 1.0) > 0.01)
          xml.fail(line, frameLabel(frame) + ": orientation of segment " +
                             metadata.segment_names[s] + " is not a unit quaternion (norm " +
                             std::to_string(norm) + ")");
        q.coeffs() /= norm;
        frame.segments[s].orientation = q;
      }
      have_orientation = true;
    } else if (name == "position") {
      readValues(frame, name, line);
      expectCount(frame, line, "segment positions", 3, nseg);
      for (std::size_t s = 0; s < nseg; ++s)
        frame.segments[s].position = {values[3 * s], values[3 * s + 1], values[3 * s + 2]};
      have_position = true;
    } else if (name == "centerOfMass") {
      readValues(frame, name, line);
      expectCount(frame, line, "centre-of-mass positions", 3, 1);
      frame.center_of_mass = Eigen::Vector3d(values[0], values[1], values[2]);
    } else if (name == "footContacts") {
      readValues(frame, name, line);
      const std::size_t expected = contact_slots.empty() ? 4 : contact_slots.size();
      expectCount(frame, line, "foot contacts", 1, expected);
      FootContacts contacts;
      bool* slots[4] = {&contacts.left_heel, &contacts.left_toe, &contacts.right_heel,
                        &contacts.right_toe};
      for (std::size_t i = 0; i < values.size(); ++i) {
        const int slot = contact_slots.empty() ? static_cast<int>(i) : contact_slots[i];
        if (slot >= 0) *slots[slot] = values[i] != 0.0;
      }
      frame.foot_contacts = contacts;
    } else if (isCheckedOnlyElement(name)) {
      // not used, but a non-finite value here is as corrupt as one in a position
      readValues(frame, name, line);
    } else if (name == "jointAngle" && options.read_joint_angles) {
      readValues(frame, name, line);
      if (!metadata.joint_names.empty())
        expectCount(frame, line, "joint angles", 3, metadata.joint_names.size());
      else if (values.size() % 3 != 0)
        expectCount(frame, line, "joint angles", 3, values.size() / 3);
      frame.joint_angles.resize(values.size());
      for (std::size_t i = 0; i < values.size(); ++i)
        frame.joint_angles[i] = values[i] * (std::numbers::pi / 180.0);
    }
  }
  if (!have_position) xml.fail(frame_line, frameLabel(frame) + " has no <position>");
  if (!have_orientation) xml.fail(frame_line, frameLabel(frame) + " has no <orientation>");
  if (const std::optional<std::string> implausible = implausibleValue(frame))
    xml.fail(frame_line, frameLabel(frame) + ": " + *implausible);
}

MvnxReader::MvnxReader(const std::string& path, MvnxOptions options)
    : impl_(std::make_unique<Impl>(path, options)) {
  impl_->readHeader();
}

MvnxReader::~MvnxReader() = default;

const MocapMetadata& MvnxReader::metadata() const {
  return impl_->metadata;
}

std::size_t MvnxReader::bytesRead() const {
  return impl_->xml.bytesRead();
}

bool MvnxReader::next(MocapFrame& frame) {
  Impl& m = *impl_;
  for (;;) {
    if (m.finished) return false;
    if (m.pending_normal) {
      m.pending_normal = false;
      m.readFrame(frame);
      return true;
    }
    const XmlPull::Event event = m.xml.next();
    if (event == XmlPull::Event::Eof)
      m.xml.fail(m.xml.line(), "truncated file: end of file before </mvnx>");
    if (event == XmlPull::Event::End) {
      if (m.xml.name() == "mvnx") m.finished = true;
      continue;
    }
    if (m.xml.name() != "frame" || m.xml.selfClosing()) continue;
    if (m.xml.attribute("type").value_or("normal") == "normal") {
      m.readFrame(frame);
      return true;
    }
    // a calibration frame after the motion: read it to keep the stream in step, then drop it
    MocapFrame late;
    m.readFrame(late);
  }
}

MocapMetadata readMvnx(const std::string& path,
                       const std::function<bool(const MocapFrame&)>& on_frame,
                       MvnxOptions options) {
  MvnxReader reader(path, options);
  MocapFrame frame;
  while (reader.next(frame))
    if (!on_frame(frame)) break;
  return reader.metadata();
}

}  // namespace mobimo::imitation
