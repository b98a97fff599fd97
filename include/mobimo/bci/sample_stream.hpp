#pragma once
// EEG samples over a local TCP socket (127.0.0.1), the live input of the streaming decoder
// (`mobimo bci decode M --socket PORT`; `mobimo bci stream FILE --port PORT` sends a recording).
// The decoder listens, an amplifier bridge connects and sends, all integers and floats
// little-endian:
//
//   stream header   8 bytes  "MBCIEEG1"
//                   u32      channel count C (1..1024)
//                   f64      sampling rate [Hz] (> 0)
//                   C x 16   channel names, ASCII, NUL-padded (10-20 labels: "C3", "Fp1")
//   frame           u64      index of the frame's first sample since the stream began
//                   u32      samples n (1..65536)
//                   n x C    f32 microvolts, sample-major (all channels of sample 0, then 1, ...)
//
// The stream ends when the sender closes the connection after a whole frame. A frame whose first
// sample is not the one after the previous frame is a stream gap: the decoder restarts and holds
// the menu (streaming.hpp). A malformed header or a frame cut short throws StreamError.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mobimo/bci/signal.hpp"

namespace mobimo::bci {

class StreamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StreamHeader {
  std::vector<std::string> channels;
  double rate_hz = 0.0;
};

struct SampleFrame {
  std::int64_t first_sample = 0;
  Eigen::MatrixXf samples;  ///< channels x n [uV]
};

/// One accepted connection (owns the socket).
class SampleStreamConnection {
 public:
  explicit SampleStreamConnection(int fd);  ///< reads and checks the stream header
  ~SampleStreamConnection();
  SampleStreamConnection(SampleStreamConnection&& other) noexcept;
  SampleStreamConnection& operator=(SampleStreamConnection&&) = delete;
  SampleStreamConnection(const SampleStreamConnection&) = delete;
  SampleStreamConnection& operator=(const SampleStreamConnection&) = delete;

  const StreamHeader& header() const { return header_; }
  /// The next frame; nullopt when the sender closed the stream between frames.
  std::optional<SampleFrame> next();

 private:
  int fd_ = -1;
  StreamHeader header_;
  std::vector<unsigned char> bytes_;  // the frame being read, reused between frames
};

/// A listening socket on 127.0.0.1 (port 0: the system picks one, see port()).
class SampleStreamListener {
 public:
  explicit SampleStreamListener(int port);
  ~SampleStreamListener();
  SampleStreamListener(const SampleStreamListener&) = delete;
  SampleStreamListener& operator=(const SampleStreamListener&) = delete;
  int port() const { return port_; }
  /// Waits up to `timeout_s` for one sender; throws StreamError on timeout.
  SampleStreamConnection accept(double timeout_s);

 private:
  int fd_ = -1;
  int port_ = 0;
};

struct StreamSendOptions {
  int block = 50;         ///< samples per frame (200 ms at 250 Hz)
  bool realtime = false;  ///< pace the frames at the recording's rate
  double gap_at = -1.0;   ///< >= 0: skip 0.5 s of frames from this time (fault injection)
  double connect_timeout_s = 5.0;
};

/// Connects to 127.0.0.1:port and sends the whole recording; returns the frames sent. Throws
/// StreamError when it cannot connect or the receiver goes away.
int sendRecording(const Recording& recording, int port, const StreamSendOptions& options = {});

}  // namespace mobimo::bci
