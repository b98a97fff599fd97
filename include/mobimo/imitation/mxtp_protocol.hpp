#pragma once
// MXTP, the Xsens MVN network streamer protocol: datagram layout, encoding, and a decoder that
// reassembles fragments into frames of the common type and counts loss, reordering, duplicates
// and malformed datagrams. No sockets here (see mxtp_udp.hpp), so everything is testable offline.
//
// A message is a 24-byte big-endian header followed by its payload (verified against captured
// packets in ../shared/data/mxtp):
//   0  "MXTP" + 2 ASCII digits: message type ("02" = pose quaternion)
//   6  u32 sample counter        10 u8 datagram counter (bit 7 set on the last fragment)
//   11 u8 item count (in this datagram)   12 u32 time code [ms]
//   16 u8 character id    17 u8 body segments    18 u8 props    19 u8 finger segments
//   20 u16 reserved       22 u16 payload size [bytes]
// Payloads (big-endian floats):
//   02 pose, quaternion: per segment u32 id (1-based), position xyz [m, Z-up], quaternion w x y z
//   01 pose, Euler: per segment u32 id, position xyz [cm, Y-up], rotation xyz [deg, Y-up],
//      R = Rz(z) Ry(y) Rx(x); the Y-up axes are (Y, Z, X) of the Z-up world
//   20 joint angles: per joint u32 parent point id, u32 child point id, rotation xyz [deg]
//   24 centre of mass: position xyz [m, Z-up]
//   12 metadata: u32 length + "key:value\n" text (name, color, timeOffset, ...)
//   13 scale: u32 segment count, per segment (u32 length + name, null-pose position xyz [m]),
//      u32 point count, per point (u16 segment id, u16 point id, name, u32 flags, xyz [m])
// A datagram may hold several messages back to back; unknown types are skipped by their payload
// size.
#include <mobimo/imitation/mocap_frame.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

namespace mobimo::imitation::mxtp {

inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::uint16_t kDefaultPort = 9763;
/// Largest UDP payload over IPv4; anything bigger is an oversize datagram.
inline constexpr std::size_t kMaxDatagramSize = 65507;

enum MessageType : int {
  kPoseEuler = 1,
  kPoseQuaternion = 2,
  kPosePositions = 3,
  kMetadata = 12,
  kScale = 13,
  kJointAngles = 20,
  kLinearKinematics = 21,
  kAngularKinematics = 22,
  kTrackerKinematics = 23,
  kCenterOfMass = 24,
  kTimeCode = 25,
};

struct Header {
  int message_type = kPoseQuaternion;  ///< the two digits after "MXTP"
  std::uint32_t sample_counter = 0;
  std::uint8_t datagram_index = 0;  ///< fragment number (bits 0-6)
  bool last_fragment = true;        ///< bit 7 of the datagram counter
  std::uint8_t item_count = 0;      ///< items in this datagram
  std::uint32_t time_code_ms = 0;
  std::uint8_t character_id = 0;
  std::uint8_t body_segments = 0;
  std::uint8_t props = 0;
  std::uint8_t finger_segments = 0;
  std::uint16_t payload_size = 0;  ///< bytes after the header
};

/// Parses the 24-byte header at the start of `bytes`; nullopt when it is short, the magic is not
/// "MXTP" or the type is not two digits.
std::optional<Header> parseHeader(std::span<const std::uint8_t> bytes);
/// Writes `header` into out[0..24).
void writeHeader(const Header& header, std::uint8_t* out);

/// Bytes per item of the pose and joint-angle payloads; 0 for other types.
std::size_t itemSize(int message_type);

/// Encodes one frame as type-02 datagrams (fragmented so that no datagram payload exceeds
/// `max_payload` bytes), appended to `datagrams`. Segment ids are index + 1.
void encodePoseQuaternion(const MocapFrame& frame, std::uint32_t sample_counter,
                          std::vector<std::vector<std::uint8_t>>& datagrams,
                          std::size_t max_payload = 1400, std::uint8_t character_id = 0);
/// Type 12 (name etc.) and type 13 (segment names and reference positions) for `metadata`.
std::vector<std::uint8_t> encodeMetadata(const std::string& name);
std::vector<std::uint8_t> encodeScale(const MocapMetadata& metadata, const MocapFrame* reference);

/// Counters of a stream. Loss, reordering and duplicates count pose samples (sample counters of
/// type 01/02 messages); packets and malformed count datagrams.
struct MxtpStats {
  std::uint64_t packets = 0;     ///< datagrams received
  std::uint64_t frames = 0;      ///< frames emitted
  std::uint64_t lost = 0;        ///< samples skipped and never received
  std::uint64_t reordered = 0;   ///< samples that arrived after a newer one
  std::uint64_t duplicated = 0;  ///< samples received again
  std::uint64_t malformed = 0;   ///< datagrams dropped as malformed (garbage, bad sizes, oversize)
  std::uint64_t skipped = 0;     ///< messages of unknown or unused types skipped
  std::uint64_t incomplete = 0;  ///< pose samples whose fragments never all arrived
};

struct DecoderOptions {
  /// Emit samples that arrive after a newer one (else they are counted and dropped, so the
  /// frames come out in time order).
  bool emit_late_frames = false;
  std::size_t max_pending_frames = 256;  ///< completed frames kept until taken
};

/// Turns datagrams into frames. Feed every datagram to `feed`; take completed frames with
/// `pop`. Segment names come from type 13 messages, else the MVN 23-segment list.
class Decoder {
 public:
  explicit Decoder(DecoderOptions options = {});

  /// Processes one datagram; returns false when it was dropped as malformed.
  bool feed(std::span<const std::uint8_t> datagram);
  /// Counts a datagram that could not be received whole (too large for the buffer).
  void countOversize();
  /// Moves the oldest completed frame into `frame`; false when none is waiting.
  bool pop(MocapFrame& frame);
  std::size_t pending() const { return ready_.size(); }

  const MxtpStats& stats() const { return stats_; }
  const MocapMetadata& metadata() const { return metadata_; }
  /// Text of the last type-12 message ("name:...\n..."), "" before one arrived.
  const std::string& metadataText() const { return metadata_text_; }

 private:
  struct Fragments {
    bool used = false;
    int message_type = 0;
    std::uint32_t sample = 0;
    std::uint32_t time_code_ms = 0;
    std::uint32_t received_mask_low = 0;  // fragments 0..31 received
    int last_index = -1;                  // index of the fragment with bit 7, -1 until seen
    std::vector<std::uint8_t> payload[32];
    std::uint64_t age = 0;
  };
  bool feedMessage(const Header& header, std::span<const std::uint8_t> payload);
  bool completePose(int message_type, std::uint32_t sample, std::uint32_t time_code_ms,
                    std::span<const std::uint8_t> payload, std::size_t items);
  bool acceptSample(std::uint32_t sample);
  bool decodePosePayload(int message_type, std::span<const std::uint8_t> payload, std::size_t items,
                         MocapFrame& frame);

  DecoderOptions options_;
  MxtpStats stats_;
  MocapMetadata metadata_;
  std::string metadata_text_;
  std::deque<MocapFrame> ready_;
  std::vector<MocapFrame> spare_;
  std::array<Fragments, 8> fragments_{};
  std::uint64_t clock_ = 0;
  // sample bookkeeping: highest sample seen and a window of received samples below it
  bool have_highest_ = false;
  std::uint32_t highest_ = 0;
  std::array<std::uint64_t, 16> window_{};  // bit k of the window: sample highest_ - k received
  std::vector<double> joint_angles_;
  std::uint32_t joint_angles_sample_ = 0;
  bool have_joint_angles_ = false;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
  std::uint32_t com_sample_ = 0;
  bool have_com_ = false;
  std::vector<std::uint8_t> scratch_;
};

}  // namespace mobimo::imitation::mxtp
