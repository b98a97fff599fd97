// BVH reader: hierarchy, unit detection, mapping selection, streamed motion with FK.
#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/frame_check.hpp>

#include "mocap_xml_pull.hpp"
#include "yaml_reading.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace mobimo::imitation {

// generated from config/mocap/*.yaml by src/imitation/CMakeLists.txt
namespace detail {
struct EmbeddedMapping {
  const char* file;
  const char* text;
};
extern const EmbeddedMapping kEmbeddedMappings[];
extern const std::size_t kEmbeddedMappingCount;
}  // namespace detail

namespace {

// Bounds past which a value is damaged input rather than a skeleton or a motion.
constexpr int kMaxBvhJointDepth = 256;       // nesting of JOINT / End Site blocks
constexpr double kMaxBvhFrames = 1e9;        // "Frames:" (116 days at 100 Hz)
constexpr double kMaxBvhChannelValue = 1e6;  // degrees or file units (10 km in centimetres)

std::string shortNumber(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

// BVH axes (Y up, character facing +Z, left +X) -> mobimo world (Z up, X forward, Y left)
const Eigen::Matrix3d& bvhToWorld() {
  static const Eigen::Matrix3d p = (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  return p;
}

struct Token {
  std::string text;
  std::size_t line = 0;
};

}  // namespace

BvhMapping parseBvhMapping(const std::string& text, const std::string& source) {
  const detail::YamlReading<MocapError> reading(source);
  BvhMapping mapping;
  try {
    const YAML::Node root = reading.load(text);
    for (const std::string& key : reading.keys(root, "a mapping")) {
      const YAML::Node value = root[key];
      if (key == "name") {
        mapping.name = reading.text(value, "name");
      } else if (key == "require") {
        mapping.require = reading.names(value, "require");
      } else if (key == "namespace") {
        mapping.name_space = reading.text(value, "namespace");
      } else if (key == "order") {
        const double order = reading.number(value, "order");
        if (order != std::floor(order) || std::abs(order) > 1e6)
          reading.fail(value, "order must be an integer");
        mapping.order = static_cast<int>(order);
      } else if (const std::optional<BodyPart> part = bodyPartFromName(key)) {
        if (!value.IsScalar() || value.Scalar().empty())
          reading.fail(value, "no joint name for '" + key + "'");
        mapping.joints[static_cast<std::size_t>(*part)] = value.Scalar();
      } else {
        reading.failAtKey(
            root, key,
            "unknown key '" + key +
                "' (expected name, order, require, namespace or a body part: pelvis, head, "
                "left_shoulder, right_shoulder, left_hand, right_hand, left_hip, "
                "right_hip, left_foot, right_foot)");
      }
    }
  } catch (const YAML::Exception& e) {
    reading.fail(e);
  }
  if (mapping.name.empty()) mapping.name = source;
  return mapping;
}

BvhMapping loadBvhMapping(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw MocapError(path + ": cannot open mapping file");
  std::ostringstream text;
  text << in.rdbuf();
  return parseBvhMapping(text.str(), path);
}

const std::vector<BvhMapping>& builtinBvhMappings() {
  static const std::vector<BvhMapping> mappings = [] {
    std::vector<BvhMapping> all;
    for (std::size_t i = 0; i < detail::kEmbeddedMappingCount; ++i)
      all.push_back(
          parseBvhMapping(detail::kEmbeddedMappings[i].text, detail::kEmbeddedMappings[i].file));
    std::stable_sort(all.begin(), all.end(),
                     [](const BvhMapping& a, const BvhMapping& b) { return a.order < b.order; });
    return all;
  }();
  return mappings;
}

struct BvhReader::Impl {
  std::string path;
  std::ifstream in;
  std::size_t line = 0;
  MocapMetadata metadata;
  std::vector<BvhJoint> joints;
  std::size_t channel_count = 0;
  int64_t declared_frames = 0;
  int64_t frames_read = 0;
  double frame_time = 0.0;
  double scale = 1.0;
  double rest_height = 0.0;
  std::optional<BvhMapping> mapping;
  SkeletonDetection detection;
  std::string raw;
  std::vector<double> values;
  std::string bad;
  // per-frame FK workspace (world, BVH axes, file units)
  std::vector<Eigen::Matrix3d> world_rotation;
  std::vector<Eigen::Vector3d> world_position;

  [[noreturn]] void fail(std::size_t at, const std::string& message) const {
    throw MocapError(path + ":" + std::to_string(at) + ": " + message);
  }
  void parseHierarchy(std::vector<Token>& tokens);
  void pose(const double* channels);  // FK into world_rotation / world_position
  void toFrame(MocapFrame& frame, double height_shift) const;
  void chooseUnit(std::optional<double> given);
  void chooseMapping(const std::optional<BvhMapping>& given);
};

void BvhReader::Impl::parseHierarchy(std::vector<Token>& tokens) {
  std::size_t t = 0;
  const auto peek = [&]() -> const Token* { return t < tokens.size() ? &tokens[t] : nullptr; };
  const auto take = [&](std::string_view what) -> const Token& {
    if (t >= tokens.size())
      fail(tokens.empty() ? line : tokens.back().line,
           "truncated hierarchy: expected " + std::string(what));
    return tokens[t++];
  };
  const auto expect = [&](std::string_view word) {
    const Token& tok = take(word);
    if (tok.text != word)
      fail(tok.line, "expected '" + std::string(word) + "', found '" + tok.text + "'");
  };
  const auto number = [&](std::string_view what) {
    const Token& tok = take(what);
    double value = 0.0;
    const char* begin = tok.text.data() + (tok.text[0] == '+' ? 1 : 0);
    const auto result = std::from_chars(begin, tok.text.data() + tok.text.size(), value);
    if (result.ec != std::errc() || result.ptr != tok.text.data() + tok.text.size() ||
        !std::isfinite(value))
      fail(tok.line, "expected a number for " + std::string(what) + ", found '" + tok.text + "'");
    return value;
  };
  // recursive descent over ROOT/JOINT/End Site blocks, depth bounded (a skeleton nests ~10 deep)
  const auto parseJoint = [&](auto&& self, int parent, bool end_site, std::string name,
                              int depth) -> void {
    if (depth > kMaxBvhJointDepth)
      fail(tokens[t > 0 ? t - 1 : 0].line,
           "joints nested deeper than " + std::to_string(kMaxBvhJointDepth) + " levels");
    const int index = static_cast<int>(joints.size());
    joints.push_back({});
    joints.back().name = std::move(name);
    joints.back().parent = parent;
    joints.back().end_site = end_site;
    expect("{");
    bool have_offset = false;
    for (;;) {
      const Token& tok = take("'}'");
      if (tok.text == "}") break;
      if (tok.text == "OFFSET") {
        Eigen::Vector3d offset;
        for (int k = 0; k < 3; ++k) offset[k] = number("OFFSET");
        joints[static_cast<std::size_t>(index)].offset = offset;
        have_offset = true;
      } else if (tok.text == "CHANNELS" && !end_site) {
        const double n = number("the channel count");
        if (n < 0 || n > 6 || n != std::floor(n))
          fail(tok.line, "channel count must be 0..6, found " + std::to_string(n));
        BvhJoint& joint = joints[static_cast<std::size_t>(index)];
        joint.first_channel = static_cast<int>(channel_count);
        for (int k = 0; k < static_cast<int>(n); ++k) {
          const Token& c = take("a channel name");
          static const std::array<std::string_view, 6> names = {
              "Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
          const auto found = std::find(names.begin(), names.end(), c.text);
          if (found == names.end()) fail(c.line, "unknown channel '" + c.text + "'");
          joints[static_cast<std::size_t>(index)].channels.push_back(
              static_cast<BvhJoint::Channel>(found - names.begin()));
        }
        channel_count += static_cast<std::size_t>(n);
      } else if (tok.text == "JOINT" && !end_site) {
        const Token& jname = take("a joint name");
        self(self, index, false, jname.text, depth + 1);
      } else if (tok.text == "End" && !end_site) {
        expect("Site");
        self(self, index, true, joints[static_cast<std::size_t>(index)].name + "_End", depth + 1);
      } else {
        fail(tok.line, "unexpected '" + tok.text + "' in joint '" +
                           joints[static_cast<std::size_t>(index)].name + "'");
      }
    }
    if (!have_offset)
      fail(line, "joint '" + joints[static_cast<std::size_t>(index)].name + "' has no OFFSET");
  };
  expect("HIERARCHY");
  while (peek() != nullptr && peek()->text == "ROOT") {
    ++t;
    const Token& name = take("a root name");
    parseJoint(parseJoint, -1, false, name.text, 1);
  }
  if (joints.empty())
    fail(tokens.empty() ? line : tokens[t < tokens.size() ? t : 0].line,
         "no ROOT joint in the hierarchy");
  if (t != tokens.size())
    fail(tokens[t].line, "unexpected '" + tokens[t].text + "' after the hierarchy");
}

void BvhReader::Impl::pose(const double* channels) {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const BvhJoint& joint = joints[j];
    Eigen::Vector3d translation = joint.offset;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      const double v =
          channels == nullptr ? 0.0 : channels[joint.first_channel + static_cast<int>(c)];
      const auto kind = static_cast<int>(joint.channels[c]);
      if (kind < 3) {
        translation[kind] = v;
        continue;
      }
      const double a = v * (std::numbers::pi / 180.0);
      const double ca = std::cos(a), sa = std::sin(a);
      Eigen::Matrix3d r;
      if (kind == 3)
        r << 1, 0, 0, 0, ca, -sa, 0, sa, ca;
      else if (kind == 4)
        r << ca, 0, sa, 0, 1, 0, -sa, 0, ca;
      else
        r << ca, -sa, 0, sa, ca, 0, 0, 0, 1;
      rotation = rotation * r;
    }
    if (joint.parent < 0) {
      world_rotation[j] = rotation;
      world_position[j] = translation;
    } else {
      const auto p = static_cast<std::size_t>(joint.parent);
      world_rotation[j] = world_rotation[p] * rotation;
      world_position[j] = world_rotation[p] * translation + world_position[p];
    }
  }
}

void BvhReader::Impl::toFrame(MocapFrame& frame, double height_shift) const {
  const Eigen::Matrix3d& p = bvhToWorld();
  frame.segments.resize(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    frame.segments[j].position = scale * (p * world_position[j]);
    frame.segments[j].position.z() += height_shift;
    frame.segments[j].orientation = Eigen::Quaterniond(p * world_rotation[j] * p.transpose());
  }
  frame.joint_angles.clear();
  frame.center_of_mass.reset();
  frame.foot_contacts.reset();
}

void BvhReader::Impl::chooseUnit(std::optional<double> given) {
  pose(nullptr);
  double low = world_position[0].y(), high = low;
  for (const Eigen::Vector3d& x : world_position) {
    low = std::min(low, x.y());
    high = std::max(high, x.y());
  }
  const double height_units = high - low;
  if (!(height_units > 0.0)) fail(1, "the rest skeleton has no height (all offsets zero?)");
  if (given) {
    scale = *given;
  } else {
    // the unit that makes the subject closest to 1.7 m (log scale)
    static constexpr std::array<double, 6> units = {1.0,    0.01,   0.001,
                                                    0.0254, 0.3048, 0.0254 / 0.45};
    double best = 0.0;
    double best_distance = 1e300;
    for (const double unit : units) {
      const double distance = std::abs(std::log(height_units * unit / 1.7));
      if (distance < best_distance) {
        best_distance = distance;
        best = unit;
      }
    }
    scale = best;
  }
  rest_height = height_units * scale;
  MocapFrame rest;
  rest.type = "rest";
  toFrame(rest, -low * scale);
  if (const std::optional<std::string> implausible = implausibleValue(rest))
    fail(1, "the rest skeleton is absurd: " + *implausible);
  metadata.calibration.push_back(std::move(rest));
}

void BvhReader::Impl::chooseMapping(const std::optional<BvhMapping>& given) {
  if (given) {
    const auto has = [&](const std::string& name) {
      return metadata.segmentIndex(name).has_value();
    };
    std::vector<std::string> named = given->require;
    named.insert(named.end(), given->joints.begin(), given->joints.end());
    for (const std::string& j : named)
      if (!j.empty() && !has(j))
        throw MocapError(path + ": mapping '" + given->name + "' names joint '" + j +
                         "', which the skeleton does not have");
    mapping = given;
    detection.convention = given->name;
    for (std::size_t i = 0; i < kBodyPartCount; ++i)
      detection.body_parts[i] =
          given->joints[i].empty() ? -1 : metadata.segmentIndex(given->joints[i]).value_or(-1);
  } else {
    RestSkeleton rest;
    rest.names = metadata.segment_names;
    rest.parents = metadata.segment_parents;
    for (const BvhJoint& joint : joints) rest.end_sites.push_back(joint.end_site);
    for (const SegmentPose& pose : metadata.calibration.front().segments)
      rest.positions.push_back(pose.position);
    detection = detectSkeleton(rest, builtinBvhMappings());
    if (!detection.detected()) return;
    BvhMapping found;
    found.name = detection.convention;
    for (std::size_t i = 0; i < kBodyPartCount; ++i)
      if (detection.body_parts[i] >= 0)
        found.joints[i] = metadata.segment_names[static_cast<std::size_t>(detection.body_parts[i])];
    mapping = std::move(found);
  }
  metadata.body_parts = detection.body_parts;
}

BvhReader::BvhReader(const std::string& path, BvhOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw MocapError(path + ": is a directory, not a motion-capture file");
  m.in.open(path, std::ios::binary);
  if (!m.in) throw MocapError(path + ": cannot open file");
  // hierarchy tokens up to MOTION
  std::vector<Token> tokens;
  bool motion = false;
  while (!motion && std::getline(m.in, m.raw)) {
    ++m.line;
    std::string_view s(m.raw);
    while (!s.empty()) {
      while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
      std::size_t n = 0;
      while (n < s.size() && !isSpace(s[n])) ++n;
      if (n == 0) break;
      const std::string_view word = s.substr(0, n);
      s.remove_prefix(n);
      if (word == "MOTION") {
        motion = true;
        break;
      }
      tokens.push_back({std::string(word), m.line});
    }
  }
  if (tokens.empty() || tokens[0].text != "HIERARCHY")
    throw MocapError(path + ":1: not a BVH file (no HIERARCHY)");
  m.parseHierarchy(tokens);
  if (!motion) m.fail(m.line, "truncated file: no MOTION section");
  // "Frames: N" and "Frame Time: T"
  const auto headerLine = [&](std::string_view key) -> double {
    while (std::getline(m.in, m.raw)) {
      ++m.line;
      const std::string_view s = trim(m.raw);
      if (s.empty()) continue;
      if (!s.starts_with(key)) m.fail(m.line, "expected '" + std::string(key) + "'");
      const std::string_view rest = trim(s.substr(key.size()));
      double value = 0.0;
      const auto result = std::from_chars(rest.data(), rest.data() + rest.size(), value);
      if (result.ec != std::errc() || result.ptr != rest.data() + rest.size() ||
          !std::isfinite(value))
        m.fail(m.line, "expected a number after '" + std::string(key) + "'");
      return value;
    }
    m.fail(m.line, "truncated file: no '" + std::string(key) + "' line");
  };
  const double frames = headerLine("Frames:");
  if (frames < 0 || frames != std::floor(frames))
    m.fail(m.line, "frame count must be a non-negative integer");
  if (frames > kMaxBvhFrames)  // also keeps the conversion to int64 defined
    m.fail(m.line, "frame count " + shortNumber(frames) + " is absurd (at most " +
                       std::to_string(static_cast<std::int64_t>(kMaxBvhFrames)) + ")");
  m.declared_frames = static_cast<int64_t>(frames);
  m.frame_time = headerLine("Frame Time:");
  if (!(m.frame_time > 0.0)) m.fail(m.line, "frame time must be positive");

  m.metadata.format = MocapFormat::Bvh;
  m.metadata.source = path;
  m.metadata.frame_rate = 1.0 / m.frame_time;
  m.metadata.frame_count = m.declared_frames;
  for (const BvhJoint& joint : m.joints) {
    m.metadata.segment_names.push_back(joint.name);
    m.metadata.segment_parents.push_back(joint.parent);
  }
  m.world_rotation.resize(m.joints.size());
  m.world_position.resize(m.joints.size());
  m.chooseUnit(options.meters_per_unit);
  m.chooseMapping(options.mapping);
}

BvhReader::~BvhReader() = default;

const MocapMetadata& BvhReader::metadata() const {
  return impl_->metadata;
}
const std::vector<BvhJoint>& BvhReader::joints() const {
  return impl_->joints;
}
double BvhReader::metersPerUnit() const {
  return impl_->scale;
}
double BvhReader::restHeight() const {
  return impl_->rest_height;
}
const std::optional<BvhMapping>& BvhReader::mapping() const {
  return impl_->mapping;
}
const SkeletonDetection& BvhReader::detection() const {
  return impl_->detection;
}

bool BvhReader::next(MocapFrame& frame) {
  Impl& m = *impl_;
  if (m.frames_read >= m.declared_frames) return false;
  for (;;) {
    if (!std::getline(m.in, m.raw))
      m.fail(m.line, "truncated file: " + std::to_string(m.frames_read) + " motion lines, " +
                         "expected " + std::to_string(m.declared_frames));
    ++m.line;
    if (!trim(m.raw).empty()) break;
  }
  if (!detail::parseNumbers(m.raw, m.values, m.bad))
    m.fail(m.line, "frame " + std::to_string(m.frames_read) + ": '" + m.bad + "' is not a number");
  if (m.values.size() != m.channel_count)
    m.fail(m.line, "frame " + std::to_string(m.frames_read) + " has " +
                       std::to_string(m.values.size()) + " channel values, expected " +
                       std::to_string(m.channel_count));
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    if (!std::isfinite(m.values[i]))
      m.fail(m.line, "frame " + std::to_string(m.frames_read) + ": channel value " +
                         std::to_string(i + 1) + " is not finite");
    if (std::abs(m.values[i]) > kMaxBvhChannelValue)
      m.fail(m.line, "frame " + std::to_string(m.frames_read) + ": channel value " +
                         std::to_string(i + 1) + " (" + shortNumber(m.values[i]) +
                         ") is absurd (at most " + "1e6 in magnitude)");
  }
  m.pose(m.values.data());
  m.toFrame(frame, 0.0);
  if (const std::optional<std::string> bad = implausibleValue(frame))
    m.fail(m.line, "frame " + std::to_string(m.frames_read) + ": " + *bad);
  frame.type = "normal";
  frame.index = m.frames_read;
  frame.time = static_cast<double>(m.frames_read) * m.frame_time;
  ++m.frames_read;
  return true;
}

}  // namespace mobimo::imitation
