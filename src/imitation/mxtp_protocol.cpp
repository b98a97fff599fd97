// MXTP datagram layout, encoding and the reassembling decoder (see mxtp_protocol.hpp).
#include <mobimo/imitation/frame_check.hpp>
#include <mobimo/imitation/mxtp_protocol.hpp>

#include <bit>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::imitation::mxtp {
namespace {

constexpr std::size_t kWindowBits = 1024;

std::uint32_t readU32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}
std::uint16_t readU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
// A position [m] a capture system can report: finite and within kMaxMocapCoordinate. A float
// of 3.4e38 is finite, but it is a damaged value, and the datagram carrying it is malformed.
bool plausibleCoordinate(const Eigen::Vector3d& p) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxMocapCoordinate;
}

float readF32(const std::uint8_t* p) {
  return std::bit_cast<float>(readU32(p));
}

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24));
  out.push_back(static_cast<std::uint8_t>(v >> 16));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}
void putF32(std::vector<std::uint8_t>& out, double v) {
  putU32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}
void putString(std::vector<std::uint8_t>& out, const std::string& s) {
  putU32(out, static_cast<std::uint32_t>(s.size()));
  out.insert(out.end(), s.begin(), s.end());
}

std::vector<std::uint8_t> message(int type, std::uint32_t sample, std::uint8_t items,
                                  std::uint8_t segments, const std::vector<std::uint8_t>& payload) {
  if (payload.size() > 0xffff) throw std::invalid_argument("MXTP payload larger than 65535 bytes");
  Header header;
  header.message_type = type;
  header.sample_counter = sample;
  header.item_count = items;
  header.body_segments = segments;
  header.payload_size = static_cast<std::uint16_t>(payload.size());
  std::vector<std::uint8_t> out(kHeaderSize);
  writeHeader(header, out.data());
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

// Euler pose (type 01): Y-up axes are (Y, Z, X) of the Z-up world
const Eigen::Matrix3d& zupToYup() {
  static const Eigen::Matrix3d p = (Eigen::Matrix3d() << 0, 1, 0, 0, 0, 1, 1, 0, 0).finished();
  return p;
}

}  // namespace

std::optional<Header> parseHeader(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kHeaderSize) return std::nullopt;
  const std::uint8_t* p = bytes.data();
  if (p[0] != 'M' || p[1] != 'X' || p[2] != 'T' || p[3] != 'P') return std::nullopt;
  if (p[4] < '0' || p[4] > '9' || p[5] < '0' || p[5] > '9') return std::nullopt;
  Header h;
  h.message_type = (p[4] - '0') * 10 + (p[5] - '0');
  h.sample_counter = readU32(p + 6);
  h.datagram_index = p[10] & 0x7f;
  h.last_fragment = (p[10] & 0x80) != 0;
  h.item_count = p[11];
  h.time_code_ms = readU32(p + 12);
  h.character_id = p[16];
  h.body_segments = p[17];
  h.props = p[18];
  h.finger_segments = p[19];
  h.payload_size = readU16(p + 22);
  return h;
}

void writeHeader(const Header& h, std::uint8_t* out) {
  out[0] = 'M';
  out[1] = 'X';
  out[2] = 'T';
  out[3] = 'P';
  out[4] = static_cast<std::uint8_t>('0' + (h.message_type / 10) % 10);
  out[5] = static_cast<std::uint8_t>('0' + h.message_type % 10);
  const auto u32 = [&](std::size_t at, std::uint32_t v) {
    out[at] = static_cast<std::uint8_t>(v >> 24);
    out[at + 1] = static_cast<std::uint8_t>(v >> 16);
    out[at + 2] = static_cast<std::uint8_t>(v >> 8);
    out[at + 3] = static_cast<std::uint8_t>(v);
  };
  u32(6, h.sample_counter);
  out[10] = static_cast<std::uint8_t>((h.datagram_index & 0x7f) | (h.last_fragment ? 0x80 : 0));
  out[11] = h.item_count;
  u32(12, h.time_code_ms);
  out[16] = h.character_id;
  out[17] = h.body_segments;
  out[18] = h.props;
  out[19] = h.finger_segments;
  out[20] = 0;
  out[21] = 0;
  out[22] = static_cast<std::uint8_t>(h.payload_size >> 8);
  out[23] = static_cast<std::uint8_t>(h.payload_size);
}

std::size_t itemSize(int message_type) {
  switch (message_type) {
    case kPoseEuler:
      return 28;
    case kPoseQuaternion:
      return 32;
    case kJointAngles:
      return 20;
    default:
      return 0;
  }
}

void encodePoseQuaternion(const MocapFrame& frame, std::uint32_t sample_counter,
                          std::vector<std::vector<std::uint8_t>>& datagrams,
                          std::size_t max_payload, std::uint8_t character_id) {
  const std::size_t n = frame.segments.size();
  const std::size_t per = std::clamp<std::size_t>(max_payload / 32, 1, 255);
  const std::size_t fragments = std::max<std::size_t>(1, (n + per - 1) / per);
  if (fragments > 32)
    throw std::invalid_argument("MXTP: " + std::to_string(n) +
                                " segments need more than 32 fragments; raise max_payload");
  const auto time_ms = static_cast<std::uint32_t>(std::llround(std::max(0.0, frame.time) * 1000.0));
  for (std::size_t f = 0; f < fragments; ++f) {
    const std::size_t begin = f * per;
    const std::size_t end = std::min(n, begin + per);
    std::vector<std::uint8_t> out(kHeaderSize);
    out.reserve(kHeaderSize + (end - begin) * 32);
    for (std::size_t s = begin; s < end; ++s) {
      const SegmentPose& pose = frame.segments[s];
      putU32(out, static_cast<std::uint32_t>(s + 1));
      for (int k = 0; k < 3; ++k) putF32(out, pose.position[k]);
      putF32(out, pose.orientation.w());
      putF32(out, pose.orientation.x());
      putF32(out, pose.orientation.y());
      putF32(out, pose.orientation.z());
    }
    Header h;
    h.message_type = kPoseQuaternion;
    h.sample_counter = sample_counter;
    h.datagram_index = static_cast<std::uint8_t>(f);
    h.last_fragment = f + 1 == fragments;
    h.item_count = static_cast<std::uint8_t>(end - begin);
    h.time_code_ms = time_ms;
    h.character_id = character_id;
    h.body_segments = static_cast<std::uint8_t>(std::min<std::size_t>(n, 255));
    h.payload_size = static_cast<std::uint16_t>(out.size() - kHeaderSize);
    writeHeader(h, out.data());
    datagrams.push_back(std::move(out));
  }
}

std::vector<std::uint8_t> encodeMetadata(const std::string& name) {
  std::vector<std::uint8_t> payload;
  putString(payload, "name:" + name + "\n");
  return message(kMetadata, 0, 1, 0, payload);
}

std::vector<std::uint8_t> encodeScale(const MocapMetadata& metadata, const MocapFrame* reference) {
  std::vector<std::uint8_t> payload;
  putU32(payload, static_cast<std::uint32_t>(metadata.segment_names.size()));
  for (std::size_t s = 0; s < metadata.segment_names.size(); ++s) {
    putString(payload, metadata.segment_names[s]);
    const Eigen::Vector3d x = reference != nullptr && s < reference->segments.size()
                                  ? reference->segments[s].position
                                  : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) putF32(payload, x[k]);
  }
  putU32(payload, 0);  // no points
  return message(
      kScale, 0, 0,
      static_cast<std::uint8_t>(std::min<std::size_t>(metadata.segment_names.size(), 255)),
      payload);
}

Decoder::Decoder(DecoderOptions options) : options_(options) {
  metadata_.format = MocapFormat::Mxtp;
  metadata_.segment_names = mvnSegmentNames();
  metadata_.segment_parents.assign(metadata_.segment_names.size(), -1);
  assignMvnBodyParts(metadata_);
}

void Decoder::countOversize() {
  ++stats_.packets;
  ++stats_.malformed;
}

bool Decoder::feed(std::span<const std::uint8_t> datagram) {
  ++stats_.packets;
  // validate the whole datagram before using any of it
  std::size_t offset = 0;
  if (datagram.size() > kMaxDatagramSize || datagram.size() < kHeaderSize) {
    ++stats_.malformed;
    return false;
  }
  while (offset < datagram.size()) {
    const std::optional<Header> h = parseHeader(datagram.subspan(offset));
    if (!h || offset + kHeaderSize + h->payload_size > datagram.size() || h->datagram_index >= 32) {
      ++stats_.malformed;
      return false;
    }
    const std::size_t item = itemSize(h->message_type);
    if (item != 0 && (h->item_count == 0 || h->payload_size != h->item_count * item)) {
      ++stats_.malformed;
      return false;
    }
    if (h->message_type == kCenterOfMass && h->payload_size != 12) {
      ++stats_.malformed;
      return false;
    }
    offset += kHeaderSize + h->payload_size;
  }
  offset = 0;
  bool ok = true;
  while (offset < datagram.size()) {
    const Header h = *parseHeader(datagram.subspan(offset));
    ok = feedMessage(h, datagram.subspan(offset + kHeaderSize, h.payload_size)) && ok;
    offset += kHeaderSize + h.payload_size;
  }
  if (!ok) ++stats_.malformed;
  return ok;
}

bool Decoder::feedMessage(const Header& h, std::span<const std::uint8_t> payload) {
  switch (h.message_type) {
    case kPoseEuler:
    case kPoseQuaternion: {
      const std::size_t item = itemSize(h.message_type);
      if (h.datagram_index == 0 && h.last_fragment) {
        return completePose(h.message_type, h.sample_counter, h.time_code_ms, payload,
                            h.item_count);
      }
      // fragmented: collect until fragments 0..last have all arrived
      ++clock_;
      Fragments* slot = nullptr;
      for (Fragments& f : fragments_)
        if (f.used && f.sample == h.sample_counter && f.message_type == h.message_type) slot = &f;
      if (slot == nullptr) {
        Fragments* oldest = &fragments_[0];
        for (Fragments& f : fragments_) {
          if (!f.used) {
            oldest = &f;
            break;
          }
          if (f.age < oldest->age) oldest = &f;
        }
        if (oldest->used) ++stats_.incomplete;
        slot = oldest;
        slot->used = true;
        slot->sample = h.sample_counter;
        slot->message_type = h.message_type;
        slot->received_mask_low = 0;
        slot->last_index = -1;
      }
      slot->age = clock_;
      slot->time_code_ms = h.time_code_ms;
      const std::uint32_t bit = std::uint32_t{1} << h.datagram_index;
      if ((slot->received_mask_low & bit) != 0) return true;  // fragment seen before
      slot->received_mask_low |= bit;
      slot->payload[h.datagram_index].assign(payload.begin(), payload.end());
      if (h.last_fragment) slot->last_index = h.datagram_index;
      if (slot->last_index < 0) return true;
      const std::uint32_t all =
          slot->last_index == 31 ? 0xffffffffu : (std::uint32_t{1} << (slot->last_index + 1)) - 1;
      if ((slot->received_mask_low & all) != all) return true;
      scratch_.clear();
      for (int k = 0; k <= slot->last_index; ++k)
        scratch_.insert(scratch_.end(), slot->payload[k].begin(), slot->payload[k].end());
      slot->used = false;
      return completePose(h.message_type, slot->sample, slot->time_code_ms, scratch_,
                          scratch_.size() / item);
    }
    case kJointAngles: {
      const std::size_t n = h.item_count;
      if (metadata_.joint_names.size() != n) {
        metadata_.joint_names.clear();
        for (std::size_t j = 0; j < n; ++j) {
          const std::uint32_t parent = readU32(payload.data() + 20 * j);
          const std::uint32_t child = readU32(payload.data() + 20 * j + 4);
          metadata_.joint_names.push_back(std::to_string(parent) + "-" + std::to_string(child));
        }
      }
      joint_angles_.resize(3 * n);
      for (std::size_t j = 0; j < n; ++j)
        for (std::size_t k = 0; k < 3; ++k) {
          const double deg = readF32(payload.data() + 20 * j + 8 + 4 * k);
          if (!(std::abs(deg) <= kMaxMocapJointAngle * (180.0 / std::numbers::pi))) return false;
          joint_angles_[3 * j + k] = deg * (std::numbers::pi / 180.0);
        }
      joint_angles_sample_ = h.sample_counter;
      have_joint_angles_ = true;
      return true;
    }
    case kCenterOfMass: {
      const Eigen::Vector3d com(readF32(payload.data()), readF32(payload.data() + 4),
                                readF32(payload.data() + 8));
      if (!plausibleCoordinate(com)) return false;
      com_ = com;
      com_sample_ = h.sample_counter;
      have_com_ = true;
      return true;
    }
    case kMetadata: {
      if (payload.size() < 4) return false;
      const std::uint32_t length = readU32(payload.data());
      if (length > payload.size() - 4) return false;
      metadata_text_.assign(reinterpret_cast<const char*>(payload.data() + 4), length);
      return true;
    }
    case kScale: {
      std::size_t at = 0;
      const auto need = [&](std::size_t n) { return at + n <= payload.size(); };
      if (!need(4)) return false;
      const std::uint32_t count = readU32(payload.data());
      at = 4;
      std::vector<std::string> names;
      MocapFrame npose;
      npose.type = "npose";
      for (std::uint32_t s = 0; s < count; ++s) {
        if (!need(4)) return false;
        const std::uint32_t length = readU32(payload.data() + at);
        at += 4;
        if (length > 256 || !need(length + 12)) return false;
        names.emplace_back(reinterpret_cast<const char*>(payload.data() + at), length);
        at += length;
        SegmentPose pose;
        pose.position = {readF32(payload.data() + at), readF32(payload.data() + at + 4),
                         readF32(payload.data() + at + 8)};
        if (!plausibleCoordinate(pose.position)) return false;
        at += 12;
        npose.segments.push_back(pose);
      }
      metadata_.segment_names = std::move(names);
      metadata_.segment_parents.assign(metadata_.segment_names.size(), -1);
      metadata_.calibration.clear();
      metadata_.calibration.push_back(std::move(npose));
      metadata_.body_parts.fill(-1);
      assignMvnBodyParts(metadata_);
      return true;
    }
    default:
      ++stats_.skipped;
      return true;
  }
}

bool Decoder::decodePosePayload(int message_type, std::span<const std::uint8_t> payload,
                                std::size_t items, MocapFrame& frame) {
  const std::size_t item = itemSize(message_type);
  if (items == 0 || payload.size() != items * item) return false;
  if (metadata_.segment_names.size() != items) {
    // no (matching) scale message: MVN names for 23 segments, numbered names otherwise
    if (items == mvnSegmentNames().size()) {
      metadata_.segment_names = mvnSegmentNames();
    } else {
      metadata_.segment_names.clear();
      for (std::size_t s = 0; s < items; ++s)
        metadata_.segment_names.push_back("segment" + std::to_string(s + 1));
    }
    metadata_.segment_parents.assign(items, -1);
    metadata_.body_parts.fill(-1);
    assignMvnBodyParts(metadata_);
  }
  frame.segments.resize(items);
  for (std::size_t i = 0; i < items; ++i) {
    const std::uint8_t* p = payload.data() + i * item;
    const std::uint32_t id = readU32(p);
    if (id < 1 || id > items) return false;
    SegmentPose& pose = frame.segments[id - 1];
    double v[7];
    const int nv = message_type == kPoseQuaternion ? 7 : 6;
    for (int k = 0; k < nv; ++k) {
      v[k] = readF32(p + 4 + 4 * k);
      if (!std::isfinite(v[k])) return false;
    }
    if (message_type == kPoseQuaternion) {
      pose.position = {v[0], v[1], v[2]};
      if (!plausibleCoordinate(pose.position)) return false;
      Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      const double norm = q.norm();
      if (std::abs(norm - 1.0) > 0.05) return false;
      q.coeffs() /= norm;
      pose.orientation = q;
    } else {
      // Y-up centimetres and R = Rz Ry Rx of (x, y, z) degrees -> Z-up metres
      const Eigen::Matrix3d& p_yz = zupToYup();
      pose.position = p_yz.transpose() * Eigen::Vector3d(v[0], v[1], v[2]) / 100.0;
      if (!plausibleCoordinate(pose.position)) return false;
      for (int k = 3; k < 6; ++k)  // Euler angles [deg]: a few turns at most
        if (!(std::abs(v[k]) <= kMaxMocapJointAngle * (180.0 / std::numbers::pi))) return false;
      const double d = std::numbers::pi / 180.0;
      const Eigen::Matrix3d r_yup = (Eigen::AngleAxisd(v[5] * d, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(v[4] * d, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(v[3] * d, Eigen::Vector3d::UnitX()))
                                        .toRotationMatrix();
      pose.orientation = Eigen::Quaterniond(p_yz.transpose() * r_yup * p_yz);
    }
  }
  return true;
}

bool Decoder::acceptSample(std::uint32_t sample) {
  const auto testBit = [&](std::size_t k) { return (window_[k / 64] >> (k % 64)) & 1u; };
  const auto setBit = [&](std::size_t k) { window_[k / 64] |= std::uint64_t{1} << (k % 64); };
  if (!have_highest_) {
    have_highest_ = true;
    highest_ = sample;
    window_.fill(0);
    setBit(0);
    return true;
  }
  const auto delta = static_cast<std::int32_t>(sample - highest_);
  if (delta > 0) {
    const auto d = static_cast<std::size_t>(delta);
    if (d >= (1u << 20)) {
      // a jump this large is a restarted stream, not loss
      window_.fill(0);
    } else {
      stats_.lost += d - 1;
      if (d >= kWindowBits) {
        window_.fill(0);
      } else {
        // shift the window towards older samples by d bits
        const std::size_t words = d / 64, bits = d % 64;
        for (std::size_t w = window_.size(); w-- > 0;) {
          std::uint64_t v = w >= words ? window_[w - words] << bits : 0;
          if (bits != 0 && w > words) v |= window_[w - words - 1] >> (64 - bits);
          window_[w] = v;
        }
      }
    }
    highest_ = sample;
    setBit(0);
    return true;
  }
  if (delta == 0) {
    ++stats_.duplicated;
    return false;
  }
  const auto k = static_cast<std::size_t>(-static_cast<std::int64_t>(delta));
  if (k >= kWindowBits) {
    ++stats_.reordered;
    return false;
  }
  if (testBit(k)) {
    ++stats_.duplicated;
    return false;
  }
  setBit(k);
  ++stats_.reordered;
  if (stats_.lost > 0) --stats_.lost;
  return options_.emit_late_frames;
}

bool Decoder::completePose(int message_type, std::uint32_t sample, std::uint32_t time_code_ms,
                           std::span<const std::uint8_t> payload, std::size_t items) {
  MocapFrame frame;
  if (!spare_.empty()) {
    frame = std::move(spare_.back());
    spare_.pop_back();
  }
  if (!decodePosePayload(message_type, payload, items, frame)) {
    spare_.push_back(std::move(frame));
    return false;  // counted as malformed by feed
  }
  if (!acceptSample(sample)) {
    spare_.push_back(std::move(frame));
    return true;
  }
  frame.type = "normal";
  frame.index = sample;
  frame.time = time_code_ms / 1000.0;
  const auto recent = [&](std::uint32_t s) {
    const auto age = static_cast<std::int32_t>(sample - s);
    return age >= 0 && age <= 2;
  };
  frame.joint_angles.clear();
  if (have_joint_angles_ && recent(joint_angles_sample_)) frame.joint_angles = joint_angles_;
  frame.center_of_mass.reset();
  if (have_com_ && recent(com_sample_)) frame.center_of_mass = com_;
  frame.foot_contacts.reset();
  if (ready_.size() >= options_.max_pending_frames) ready_.pop_front();
  ready_.push_back(std::move(frame));
  ++stats_.frames;
  return true;
}

bool Decoder::pop(MocapFrame& frame) {
  if (ready_.empty()) return false;
  spare_.push_back(std::move(frame));
  frame = std::move(ready_.front());
  ready_.pop_front();
  if (spare_.size() > 8) spare_.pop_back();
  return true;
}

}  // namespace mobimo::imitation::mxtp
