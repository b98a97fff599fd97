// EEG samples over a local TCP socket (include/mobimo/bci/sample_stream.hpp): POSIX sockets,
// explicit little-endian encoding (the framing does not depend on the host's byte order).
#include "mobimo/bci/sample_stream.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

namespace mobimo::bci {
namespace {

constexpr std::array<char, 8> kMagic = {'M', 'B', 'C', 'I', 'E', 'E', 'G', '1'};
constexpr std::size_t kNameBytes = 16;
constexpr std::uint32_t kMaxChannels = 1024;
constexpr std::uint32_t kMaxFrameSamples = 65536;

std::string errnoText() {
  return std::strerror(errno);
}

// Reads exactly n bytes; false when the peer closed before the first byte (clean end), throws
// when it closed in the middle.
bool readExactly(int fd, void* data, std::size_t n, const char* what) {
  auto* p = static_cast<unsigned char*>(data);
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::recv(fd, p + got, n - got, 0);
    if (r == 0) {
      if (got == 0) return false;
      throw StreamError(std::string("sample stream: connection closed inside the ") + what + " (" +
                        std::to_string(got) + " of " + std::to_string(n) + " bytes)");
    }
    if (r < 0) {
      if (errno == EINTR) continue;
      throw StreamError(std::string("sample stream: receiving the ") + what + ": " + errnoText());
    }
    got += static_cast<std::size_t>(r);
  }
  return true;
}

void writeAll(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t sent = 0;
  while (sent < n) {
    const ssize_t r = ::send(fd, p + sent, n - sent, MSG_NOSIGNAL);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw StreamError("sample stream: sending: " + errnoText());
    }
    sent += static_cast<std::size_t>(r);
  }
}

template <typename T>
T fromLittle(const unsigned char* p) {
  using U = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  U u = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) u |= static_cast<U>(p[i]) << (8 * i);
  return std::bit_cast<T>(u);
}

template <typename T>
void appendLittle(std::vector<unsigned char>& out, T value) {
  using U = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  const U u = std::bit_cast<U>(value);
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<unsigned char>(u >> (8 * i)));
}

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

}  // namespace

SampleStreamConnection::SampleStreamConnection(int fd) : fd_(fd) {
  try {
    std::array<unsigned char, 8 + 4 + 8> fixed{};
    if (!readExactly(fd_, fixed.data(), kMagic.size(), "stream header") ||
        !std::equal(kMagic.begin(), kMagic.end(), fixed.begin(),
                    [](char m, unsigned char b) { return static_cast<unsigned char>(m) == b; }))
      throw StreamError("sample stream: not a mobimo EEG stream (no \"MBCIEEG1\" header)");
    if (!readExactly(fd_, fixed.data() + 8, 12, "stream header"))
      throw StreamError("sample stream: the sender closed inside the stream header");
    const auto channels = fromLittle<std::uint32_t>(fixed.data() + 8);
    header_.rate_hz = fromLittle<double>(fixed.data() + 12);
    if (channels < 1 || channels > kMaxChannels)
      throw StreamError("sample stream: channel count " + std::to_string(channels) +
                        " outside 1.." + std::to_string(kMaxChannels));
    if (!(header_.rate_hz > 0) || !std::isfinite(header_.rate_hz))
      throw StreamError("sample stream: sampling rate must be positive");
    std::vector<char> names(channels * kNameBytes);
    if (!readExactly(fd_, names.data(), names.size(), "channel names"))
      throw StreamError("sample stream: the sender closed before the channel names");
    for (std::uint32_t c = 0; c < channels; ++c) {
      const char* n = names.data() + c * kNameBytes;
      header_.channels.emplace_back(n, strnlen(n, kNameBytes));
    }
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

SampleStreamConnection::~SampleStreamConnection() {
  if (fd_ >= 0) ::close(fd_);
}

SampleStreamConnection::SampleStreamConnection(SampleStreamConnection&& other) noexcept
    : fd_(other.fd_), header_(std::move(other.header_)), bytes_(std::move(other.bytes_)) {
  other.fd_ = -1;
}

std::optional<SampleFrame> SampleStreamConnection::next() {
  std::array<unsigned char, 12> head{};
  if (!readExactly(fd_, head.data(), head.size(), "frame header")) return std::nullopt;
  SampleFrame frame;
  frame.first_sample = static_cast<std::int64_t>(fromLittle<std::uint64_t>(head.data()));
  const auto n = fromLittle<std::uint32_t>(head.data() + 8);
  if (n < 1 || n > kMaxFrameSamples)
    throw StreamError("sample stream: frame of " + std::to_string(n) + " samples outside 1.." +
                      std::to_string(kMaxFrameSamples));
  const auto c = static_cast<long>(header_.channels.size());
  bytes_.resize(static_cast<std::size_t>(c) * n * 4);
  if (!readExactly(fd_, bytes_.data(), bytes_.size(), "frame samples"))
    throw StreamError("sample stream: connection closed inside a frame");
  frame.samples.resize(c, n);
  for (std::uint32_t k = 0; k < n; ++k)
    for (long ch = 0; ch < c; ++ch)
      frame.samples(ch, k) = fromLittle<float>(bytes_.data() + 4 * (k * c + ch));
  return frame;
}

SampleStreamListener::SampleStreamListener(int port) {
  if (port < 0 || port > 65535) throw StreamError("sample stream: port outside 0..65535");
  fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd_ < 0) throw StreamError("sample stream: socket: " + errnoText());
  const int yes = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in a = loopback(port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 1) != 0) {
    const std::string why = errnoText();
    ::close(fd_);
    throw StreamError("sample stream: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " +
                      why);
  }
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

SampleStreamListener::~SampleStreamListener() {
  if (fd_ >= 0) ::close(fd_);
}

SampleStreamConnection SampleStreamListener::accept(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>(std::lround(std::max(0.0, timeout_s) * 1000));
  const int ready = ::poll(&p, 1, ms);
  if (ready <= 0)
    throw StreamError("sample stream: no sender connected to 127.0.0.1:" + std::to_string(port_) +
                      " within " + std::to_string(timeout_s) + " s");
  const int fd = ::accept(fd_, nullptr, nullptr);
  if (fd < 0) throw StreamError("sample stream: accept: " + errnoText());
  return SampleStreamConnection(fd);
}

int sendRecording(const Recording& rec, int port, const StreamSendOptions& o) {
  if (o.block < 1 || o.block > static_cast<int>(kMaxFrameSamples))
    throw StreamError("sample stream: block outside 1..65536 samples");
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw StreamError("sample stream: socket: " + errnoText());
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const sockaddr_in a = loopback(port);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(o.connect_timeout_s);
  while (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    if (std::chrono::steady_clock::now() > deadline)
      throw StreamError("sample stream: cannot connect to 127.0.0.1:" + std::to_string(port) +
                        ": " + errnoText());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::vector<unsigned char> out(kMagic.begin(), kMagic.end());
  const auto channels = static_cast<long>(rec.channels.size());
  appendLittle(out, static_cast<std::uint32_t>(channels));
  appendLittle(out, rec.rate_hz);
  for (const std::string& name : rec.channels) {
    std::array<unsigned char, kNameBytes> n{};
    std::copy_n(name.begin(), std::min(name.size(), kNameBytes), n.begin());
    out.insert(out.end(), n.begin(), n.end());
  }
  writeAll(fd, out.data(), out.size());
  const auto wall0 = std::chrono::steady_clock::now();
  int frames = 0;
  for (long at = 0; at < rec.samples(); at += o.block) {
    const long n = std::min<long>(o.block, rec.samples() - at);
    const double t = static_cast<double>(at) / rec.rate_hz;
    if (o.gap_at >= 0 && t >= o.gap_at && t < o.gap_at + 0.5) continue;
    if (o.realtime) std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(t));
    out.clear();
    appendLittle(out, static_cast<std::uint64_t>(at));
    appendLittle(out, static_cast<std::uint32_t>(n));
    for (long k = 0; k < n; ++k)
      for (long c = 0; c < channels; ++c) appendLittle(out, rec.data(c, at + k));
    writeAll(fd, out.data(), out.size());
    ++frames;
  }
  return frames;
}

}  // namespace mobimo::bci
