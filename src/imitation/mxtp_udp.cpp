// MXTP over UDP: receiver and fault-injecting sender (see mxtp_udp.hpp).
#include <mobimo/imitation/mxtp_udp.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <thread>

namespace mobimo::imitation::mxtp {
namespace {

sockaddr_in makeAddress(const std::string& host, std::uint16_t port) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1)
    throw MocapError("'" + host + "' is not an IPv4 address");
  return address;
}

std::string endpointText(const std::string& host, std::uint16_t port) {
  return host + ":" + std::to_string(port);
}

}  // namespace

std::pair<std::string, std::uint16_t> parseEndpoint(const std::string& text) {
  std::string s = text;
  if (s.starts_with("udp://")) s = s.substr(6);
  const std::size_t colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size())
    throw MocapError("'" + text + "' is not HOST:PORT (e.g. 127.0.0.1:9763)");
  unsigned port = 0;
  const char* begin = s.data() + colon + 1;
  const auto result = std::from_chars(begin, s.data() + s.size(), port);
  if (result.ec != std::errc() || result.ptr != s.data() + s.size() || port == 0 || port > 65535)
    throw MocapError("'" + text + "': port must be 1..65535");
  std::string host = s.substr(0, colon);
  if (host == "localhost") host = "127.0.0.1";
  makeAddress(host, static_cast<std::uint16_t>(port));  // validates the host
  return {host, static_cast<std::uint16_t>(port)};
}

Receiver::Receiver(ReceiverOptions options)
    : decoder_(options.decoder), buffer_(kMaxDatagramSize + 1) {
  const sockaddr_in address = makeAddress(options.host, options.port);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw MocapError("cannot create a UDP socket: " + std::string(std::strerror(errno)));
  const int size = options.socket_buffer_bytes;
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof(size));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw MocapError("cannot listen on udp://" + endpointText(options.host, options.port) + ": " +
                     reason);
  }
  sockaddr_in bound{};
  socklen_t length = sizeof(bound);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &length);
  port_ = ntohs(bound.sin_port);
}

Receiver::~Receiver() {
  if (fd_ >= 0) ::close(fd_);
}

void Receiver::drainSocket() {
  for (;;) {
    const ssize_t got = ::recv(fd_, buffer_.data(), buffer_.size(), MSG_TRUNC);
    if (got < 0) {
      if (errno == EINTR) continue;
      return;  // EAGAIN: nothing more for now
    }
    if (static_cast<std::size_t>(got) > kMaxDatagramSize)
      decoder_.countOversize();
    else
      decoder_.feed({buffer_.data(), static_cast<std::size_t>(got)});
  }
}

ReceiveStatus Receiver::receive(MocapFrame& frame, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (decoder_.pop(frame)) return ReceiveStatus::Frame;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
    if (ready > 0) drainSocket();
    if (decoder_.pop(frame)) return ReceiveStatus::Frame;
    if (ready == 0 || std::chrono::steady_clock::now() >= deadline) return ReceiveStatus::Timeout;
  }
}

Sender::Sender(SenderOptions options) : options_(std::move(options)), rng_(options_.faults.seed) {
  const sockaddr_in address = makeAddress(options_.host, options_.port);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw MocapError("cannot create a UDP socket: " + std::string(std::strerror(errno)));
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw MocapError("cannot send to udp://" + endpointText(options_.host, options_.port) + ": " +
                     reason);
  }
  const FaultInjection& f = options_.faults;
  for (const double p : {f.loss, f.reorder, f.duplicate, f.garbage})
    if (!(p >= 0.0 && p <= 1.0)) throw MocapError("fault probabilities must be in [0, 1]");
  if (f.loss + f.reorder + f.duplicate > 1.0)
    throw MocapError("loss + reorder + dup probabilities must not exceed 1");
}

Sender::~Sender() {
  if (fd_ >= 0) ::close(fd_);
}

void Sender::sendDatagram(const std::vector<std::uint8_t>& datagram) {
  // a refused send (no listener yet on loopback) is not an error for a streamer
  (void)::send(fd_, datagram.data(), datagram.size(), 0);
  ++stats_.datagrams;
}

void Sender::sendSample(const std::vector<std::vector<std::uint8_t>>& datagrams) {
  for (const auto& d : datagrams) sendDatagram(d);
}

void Sender::sendMetadata(const MocapMetadata& metadata) {
  sendDatagram(encodeMetadata(options_.name));
  sendDatagram(encodeScale(metadata, metadata.reference()));
}

void Sender::waitForSlot() {
  if (options_.rate_hz <= 0.0) return;
  const auto now = std::chrono::steady_clock::now();
  if (next_slot_.time_since_epoch().count() == 0 || next_slot_ < now - std::chrono::seconds(1))
    next_slot_ = now;
  std::this_thread::sleep_until(next_slot_);
  next_slot_ += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / options_.rate_hz));
}

void Sender::send(const MocapFrame& frame) {
  waitForSlot();
  current_.clear();
  encodePoseQuaternion(frame, sample_++, current_, options_.max_payload);
  ++stats_.frames;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const FaultInjection& f = options_.faults;
  const double u = uniform(rng_);
  const bool garbage = uniform(rng_) < f.garbage;
  if (force_clean_) {
    // the sample after a held one goes out as is, then the held one (late)
    force_clean_ = false;
    sendSample(current_);
    sendSample(held_);
    holding_ = false;
    ++stats_.reordered;
  } else if (u < f.loss) {
    ++stats_.lost;
  } else if (u < f.loss + f.reorder) {
    held_.swap(current_);
    holding_ = true;
    force_clean_ = true;
  } else if (u < f.loss + f.reorder + f.duplicate) {
    sendSample(current_);
    sendSample(current_);
    ++stats_.duplicated;
  } else {
    sendSample(current_);
  }
  if (garbage) {
    // random bytes, half of them behind a plausible "MXTP02" header with a wrong size
    std::uniform_int_distribution<int> byte(0, 255);
    std::uniform_int_distribution<std::size_t> length(1, 1500);
    std::vector<std::uint8_t> junk(length(rng_));
    for (std::uint8_t& b : junk) b = static_cast<std::uint8_t>(byte(rng_));
    if (uniform(rng_) < 0.5 && junk.size() >= kHeaderSize) {
      Header h;
      h.sample_counter = sample_;
      h.item_count = 23;
      h.payload_size = static_cast<std::uint16_t>(junk.size());  // claims more than it holds
      writeHeader(h, junk.data());
    } else if (junk.size() >= 4 && junk[0] == 'M') {
      junk[0] = 'm';  // never a valid magic by chance
    }
    sendDatagram(junk);
    ++stats_.garbage;
  }
}

void Sender::flush() {
  if (!holding_) return;
  sendSample(held_);  // nothing came after it: not reordered after all
  holding_ = false;
  force_clean_ = false;
}

SenderStats streamRecording(MocapReader& reader, Sender& sender, std::int64_t max_frames) {
  sender.sendMetadata(reader.metadata());
  MocapFrame frame;
  std::int64_t sent = 0;
  while ((max_frames < 0 || sent < max_frames) && reader.next(frame)) {
    sender.send(frame);
    ++sent;
  }
  sender.flush();
  return sender.stats();
}

}  // namespace mobimo::imitation::mxtp
