// Samples over a local socket: a recording sent frame by frame gives the decoder exactly the
// commands of the EDF replay of the same file; a stream gap holds the menu; a malformed stream
// is refused with a reason.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <string>

#include "mobimo/bci/experiments.hpp"
#include "mobimo/bci/sample_stream.hpp"
#include "mobimo/bci/synth.hpp"

namespace mobimo::bci {
namespace {

// A fixed net whose class logits follow the band power of C3, Cz and C4 (square, mean pool,
// log): its commands change with the signal, so agreement is not agreement on silence.
DecoderModel powerModel() {
  DecoderModel m;
  m.net.channels = 3;
  m.net.classes = 5;
  DenseOp mix;
  mix.type = DenseOp::Type::Conv;
  mix.in = 3;
  mix.out = 3;
  mix.kernel = 1;
  mix.weight = Eigen::MatrixXf::Identity(3, 3);
  mix.bias = Eigen::VectorXf::Zero(3);
  DenseOp sq;
  sq.type = DenseOp::Type::Square;
  sq.in = sq.out = 3;
  DenseOp pool = sq;
  pool.type = DenseOp::Type::AvgPool;
  pool.kernel = 50;
  DenseOp log = sq;
  log.type = DenseOp::Type::SafeLog;
  DenseOp cls;
  cls.type = DenseOp::Type::Conv;
  cls.in = 3;
  cls.out = 5;
  cls.kernel = 1;
  cls.weight.resize(5, 3);
  cls.weight << -4, 2, 2, 2, -4, 2, 2, 2, -4, 1, 1, 1, 0, 0, 0;
  cls.bias = Eigen::VectorXf::Zero(5);
  m.net.branches.push_back({mix, sq, pool, log, cls});
  m.meta.channels = {"C3", "Cz", "C4"};
  m.meta.rate_hz = 250;
  return m;
}

std::string sessionFile() {
  SynthOptions o;
  o.separability = 1.5;
  TrialSchedule s;
  s.trials = 10;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mobimo_stream_" + std::to_string(::getpid()) + ".edf"))
                               .string();
  writeEdf(path, synthesizeSession(o, s, 11));
  return path;
}

ReplayResult overSocket(const DecoderModel& m, const std::string& edf,
                        const StreamSendOptions& send, DecoderOptions decoder = {}) {
  const Recording rec = readRecordingFile(edf);  // before the decoder opens it for the cues
  std::promise<int> port;
  std::future<int> ready = port.get_future();
  SocketDecodeOptions so;
  so.decoder = decoder;
  so.cues = edf;
  so.accept_timeout_s = 20;
  so.on_listening = [&port](int p) { port.set_value(p); };
  auto decoded = std::async(std::launch::async, [&] { return decodeSocketStream(m, "fixed", so); });
  if (ready.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    decoded.get();  // the decoder failed before listening: rethrow its error
    ADD_FAILURE() << "the decoder never listened";
    return {};
  }
  const int frames = sendRecording(rec, ready.get(), send);
  EXPECT_GT(frames, 0);
  return decoded.get();
}

TEST(SampleStream, TheSocketGivesTheCommandsOfTheFileReplay) {
  const DecoderModel m = powerModel();
  const std::string edf = sessionFile();
  const ReplayResult file = replayDecoding(m, "fixed", edf, {});
  ASSERT_GE(file.commands.size(), 5u) << "the fixed net should emit commands";
  // frames of 50 (the replay's 200-ms blocks) and of 17 samples: the same commands
  for (const int block : {50, 17}) {
    StreamSendOptions send;
    send.block = block;
    const ReplayResult sock = overSocket(m, edf, send);
    ASSERT_EQ(sock.commands.size(), file.commands.size()) << "block " << block;
    for (std::size_t k = 0; k < file.commands.size(); ++k) {
      EXPECT_EQ(sock.commands[k].task, file.commands[k].task) << k;
      EXPECT_NEAR(sock.commands[k].time_s, file.commands[k].time_s, 1e-9) << k;
      EXPECT_NEAR(sock.commands[k].confidence, file.commands[k].confidence, 1e-6) << k;
    }
    EXPECT_EQ(sock.correct_commands, file.correct_commands);
    EXPECT_EQ(sock.trials, file.trials);
    EXPECT_EQ(sock.gaps, 0);
  }
  // a gap of 0.5 s at 10 s: counted, and no command until the net is warm again
  StreamSendOptions gap;
  gap.gap_at = 10.0;
  const ReplayResult held = overSocket(m, edf, gap);
  EXPECT_EQ(held.gaps, 1);
  const double warm_again = 10.5 + m.net.receptiveField() / 250.0;
  for (const auto& c : held.commands)
    EXPECT_FALSE(c.time_s > 10.0 && c.time_s < warm_again - 1e-9) << c.time_s;
  std::filesystem::remove(edf);
}

TEST(SampleStream, AMalformedStreamIsRefusedWithAReason) {
  SampleStreamListener listener(0);
  ASSERT_GT(listener.port(), 0);
  auto sender = std::async(std::launch::async, [port = listener.port()] {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      const char junk[] = "GET / HTTP/1.1\r\n\r\n";
      ::send(fd, junk, sizeof junk, MSG_NOSIGNAL);
    }
    ::close(fd);
  });
  try {
    listener.accept(10);
    FAIL() << "an HTTP request accepted as an EEG stream";
  } catch (const StreamError& e) {
    EXPECT_NE(std::string(e.what()).find("MBCIEEG1"), std::string::npos) << e.what();
  }
  sender.get();
  // nobody connects: a timeout with the port in the message
  SampleStreamListener idle(0);
  try {
    idle.accept(0.05);
    FAIL() << "accepted without a sender";
  } catch (const StreamError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(idle.port())), std::string::npos);
  }
}

}  // namespace
}  // namespace mobimo::bci
