// MXTP over UDP on 127.0.0.1: a fault-injected stream is received with counters equal to the
// injected faults; garbage and oversize datagrams are counted drops. Bounded in time and packets.
#include <mobimo/imitation/mvnx_reader.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>
#include <vector>

#include "mocap_test_support.hpp"

namespace mobimo::imitation::mxtp {
namespace {

using Bytes = std::vector<std::uint8_t>;

MocapFrame syntheticFrame(double time) {
  MocapFrame f;
  f.time = time;
  f.segments.resize(23);
  for (std::size_t s = 0; s < 23; ++s) f.segments[s].position = {0.0, 0.01 * s, time};
  return f;
}

struct LoopbackRun {
  SenderStats sent;
  MxtpStats received;
  std::size_t frames = 0;
};

// sends `count` frames through the faults and receives them on an ephemeral port
LoopbackRun loopback(const FaultInjection& faults, int count, std::size_t max_payload = 1400) {
  ReceiverOptions ro;
  ro.port = 0;
  Receiver receiver(ro);
  SenderOptions so;
  so.port = receiver.port();
  so.rate_hz = 4000.0;
  so.faults = faults;
  so.max_payload = max_payload;
  LoopbackRun run;
  std::thread sender_thread([&] {
    Sender sender(so);
    MocapMetadata meta;
    meta.segment_names = mvnSegmentNames();
    sender.sendMetadata(meta);
    // first and last samples clean: loss before the first or after the last is invisible
    for (int k = 0; k < count; ++k) {
      sender.setFaults(k == 0 || k == count - 1 ? FaultInjection{} : faults);
      sender.send(syntheticFrame(k / 30.0));
    }
    sender.flush();
    run.sent = sender.stats();
  });
  MocapFrame frame;
  double last = -1.0;
  while (receiver.receive(frame, std::chrono::milliseconds(300)) == ReceiveStatus::Frame) {
    EXPECT_GT(frame.time, last);  // time order: late samples are dropped
    last = frame.time;
    ++run.frames;
  }
  sender_thread.join();
  run.received = receiver.stats();
  return run;
}

TEST(MxtpUdp, CleanLoopbackDeliversEveryFrame) {
  const LoopbackRun run = loopback({}, 300);
  EXPECT_EQ(run.frames, 300u);
  EXPECT_EQ(run.received.frames, 300u);
  EXPECT_EQ(run.received.packets, 302u);  // + metadata and scale
  EXPECT_EQ(
      run.received.lost + run.received.reordered + run.received.duplicated + run.received.malformed,
      0u);
}

TEST(MxtpUdp, FaultCountersMatchTheInjectedFaults) {
  FaultInjection faults;
  faults.loss = 0.2;
  faults.reorder = 0.1;
  faults.duplicate = 0.05;
  faults.garbage = 0.05;
  faults.seed = 42;
  const LoopbackRun run = loopback(faults, 600);
  ASSERT_GT(run.sent.lost, 50u);
  ASSERT_GT(run.sent.reordered, 20u);
  ASSERT_GT(run.sent.duplicated, 5u);
  ASSERT_GT(run.sent.garbage, 5u);
  EXPECT_EQ(run.received.packets, run.sent.datagrams);
  EXPECT_EQ(run.received.lost, run.sent.lost);
  EXPECT_EQ(run.received.reordered, run.sent.reordered);
  EXPECT_EQ(run.received.duplicated, run.sent.duplicated);
  EXPECT_EQ(run.received.malformed, run.sent.garbage);
  EXPECT_EQ(run.frames, 600u - run.sent.lost - run.sent.reordered);
}

TEST(MxtpUdp, FragmentedStreamWithFaults) {
  FaultInjection faults;
  faults.loss = 0.1;
  faults.duplicate = 0.1;
  faults.seed = 7;
  const LoopbackRun run =
      loopback(faults, 200, 200);  // 6 segments per datagram: 4 fragments a frame
  EXPECT_EQ(run.received.lost, run.sent.lost);
  EXPECT_EQ(run.received.duplicated, run.sent.duplicated);
  EXPECT_EQ(run.frames, 200u - run.sent.lost);
  EXPECT_EQ(run.received.malformed, 0u);
}

TEST(MxtpUdp, GarbageAndOversizeDatagramsAreCountedDrops) {
  ReceiverOptions ro;
  ro.port = 0;
  Receiver receiver(ro);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(receiver.port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const auto sendBytes = [&](const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(
        ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)),
        static_cast<ssize_t>(b.size()));
  };
  int buffer = 1 << 20;
  ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &buffer, sizeof(buffer));
  sendBytes(std::vector<std::uint8_t>(3, 'M'));
  sendBytes(std::vector<std::uint8_t>(1500, 0xff));
  std::vector<Bytes> pose;
  encodePoseQuaternion(syntheticFrame(0.0), 1, pose);
  Bytes oversize = pose[0];
  oversize.resize(60000, 0);  // a big datagram whose header declares 736 bytes
  sendBytes(oversize);
  sendBytes(pose[0]);
  ::close(fd);
  MocapFrame frame;
  ASSERT_EQ(receiver.receive(frame, std::chrono::milliseconds(2000)), ReceiveStatus::Frame);
  EXPECT_EQ(receiver.stats().packets, 4u);
  EXPECT_EQ(receiver.stats().malformed, 3u);
  EXPECT_EQ(receiver.stats().frames, 1u);
  EXPECT_EQ(receiver.receive(frame, std::chrono::milliseconds(20)), ReceiveStatus::Timeout);
}

TEST(MxtpUdp, RecordingStreamsThroughTheSender) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  ReceiverOptions ro;
  ro.port = 0;
  Receiver receiver(ro);
  SenderOptions so;
  so.port = receiver.port();
  so.rate_hz = 2000.0;
  SenderStats sent;
  std::thread t([&] {
    MvnxReader reader(path);
    Sender sender(so);
    sent = streamRecording(reader, sender);
  });
  MvnxReader expected(path);
  MocapFrame want, got;
  std::size_t n = 0;
  while (receiver.receive(got, std::chrono::milliseconds(300)) == ReceiveStatus::Frame) {
    ASSERT_TRUE(expected.next(want));
    for (std::size_t s = 0; s < 23; ++s)
      ASSERT_LT((got.segments[s].position - want.segments[s].position).norm(), 1e-6);
    ++n;
  }
  t.join();
  EXPECT_EQ(n, sent.frames);
  EXPECT_EQ(n, 112u);
  // the T-pose travelled in the scale message (MXTP's null-pose positions)
  ASSERT_NE(receiver.metadata().calibrationFrame("npose"), nullptr);
  EXPECT_EQ(receiver.metadata().segment_names, expected.metadata().segment_names);
}

TEST(MxtpUdp, EndpointsAndBindErrors) {
  EXPECT_EQ(parseEndpoint("127.0.0.1:9763"),
            std::make_pair(std::string("127.0.0.1"), std::uint16_t{9763}));
  EXPECT_EQ(parseEndpoint("udp://localhost:5000").second, 5000);
  EXPECT_THROW(parseEndpoint("127.0.0.1"), MocapError);
  EXPECT_THROW(parseEndpoint("127.0.0.1:99999"), MocapError);
  EXPECT_THROW(parseEndpoint("nohost:80"), MocapError);
  ReceiverOptions ro;
  ro.port = 0;
  Receiver first(ro);
  ro.port = first.port();
  EXPECT_THROW(Receiver second(ro), MocapError);  // port in use
}

}  // namespace
}  // namespace mobimo::imitation::mxtp
