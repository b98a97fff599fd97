#pragma once
// MXTP over UDP: a receiver producing frames of the common type and a sender that streams a
// recording as type-02 datagrams at a rate, with seeded fault injection for tests and demos.
// POSIX sockets, closed by the destructors (RAII).
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/mxtp_protocol.hpp>

#include <chrono>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace mobimo::imitation::mxtp {

/// "127.0.0.1:9763" -> host and port; throws MocapError naming the text when malformed.
std::pair<std::string, std::uint16_t> parseEndpoint(const std::string& text);

struct ReceiverOptions {
  std::string host = "127.0.0.1";     ///< IPv4 address to bind
  std::uint16_t port = kDefaultPort;  ///< 0 = any free port (see Receiver::port)
  int socket_buffer_bytes = 4 << 20;  ///< SO_RCVBUF request
  DecoderOptions decoder;
};

enum class ReceiveStatus { Frame, Timeout };

class Receiver {
 public:
  /// Binds a non-blocking UDP socket; throws MocapError naming host:port on failure.
  explicit Receiver(ReceiverOptions options = {});
  ~Receiver();
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  std::uint16_t port() const { return port_; }
  /// Waits up to `timeout` for the next frame, decoding every datagram that arrives meanwhile.
  ReceiveStatus receive(MocapFrame& frame, std::chrono::milliseconds timeout);
  const MxtpStats& stats() const { return decoder_.stats(); }
  const MocapMetadata& metadata() const { return decoder_.metadata(); }

 private:
  void drainSocket();
  int fd_ = -1;
  std::uint16_t port_ = 0;
  Decoder decoder_;
  std::vector<std::uint8_t> buffer_;
};

/// Faults applied per sample by the sender, each with its probability; at most one of loss,
/// reorder (sent after the next sample) and duplicate per sample, plus independently a garbage
/// datagram after it. Seeded, so a run is reproducible.
struct FaultInjection {
  double loss = 0.0;
  double reorder = 0.0;
  double duplicate = 0.0;
  double garbage = 0.0;
  std::uint64_t seed = 1;
};

/// What the sender did: receivers should report the same lost/reordered/duplicated/malformed.
struct SenderStats {
  std::uint64_t frames = 0;      ///< samples offered
  std::uint64_t datagrams = 0;   ///< datagrams sent (pose, metadata, garbage)
  std::uint64_t lost = 0;        ///< samples dropped
  std::uint64_t reordered = 0;   ///< samples sent after the following one
  std::uint64_t duplicated = 0;  ///< samples sent twice
  std::uint64_t garbage = 0;     ///< garbage datagrams sent
};

struct SenderOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = kDefaultPort;
  double rate_hz = 30.0;  ///< samples per second; <= 0 sends as fast as possible
  FaultInjection faults;
  std::size_t max_payload = 1400;  ///< fragment pose payloads above this many bytes
  std::string name = "mobimo";     ///< sent in the type-12 metadata message
};

class Sender {
 public:
  /// Opens a UDP socket towards host:port; throws MocapError on failure.
  explicit Sender(SenderOptions options);
  ~Sender();
  Sender(const Sender&) = delete;
  Sender& operator=(const Sender&) = delete;

  /// Sends the type-12 and type-13 messages describing the stream (segment names).
  void sendMetadata(const MocapMetadata& metadata);
  /// Sends one sample (waiting for its slot at the rate), applying the faults.
  void send(const MocapFrame& frame);
  /// Changes the faults from the next sample on (e.g. a clean first and last sample, since a
  /// receiver cannot see loss before its first or after its last sample).
  void setFaults(const FaultInjection& faults) { options_.faults = faults; }
  /// Sends a sample still held back for reordering.
  void flush();
  const SenderStats& stats() const { return stats_; }

 private:
  void sendDatagram(const std::vector<std::uint8_t>& datagram);
  void sendSample(const std::vector<std::vector<std::uint8_t>>& datagrams);
  void waitForSlot();

  SenderOptions options_;
  int fd_ = -1;
  SenderStats stats_;
  std::mt19937_64 rng_;
  std::uint32_t sample_ = 0;
  bool holding_ = false;
  bool force_clean_ = false;
  std::vector<std::vector<std::uint8_t>> held_;
  std::vector<std::vector<std::uint8_t>> current_;
  std::chrono::steady_clock::time_point next_slot_{};
};

/// Streams every frame of `reader` through `sender` (metadata first); returns the sender stats.
SenderStats streamRecording(MocapReader& reader, Sender& sender, std::int64_t max_frames = -1);

}  // namespace mobimo::imitation::mxtp
