// mobimo mxtp send / mxtp listen: the Xsens MXTP live stream (mocap info: mocap_command.cpp).
#include "cli.hpp"

#ifdef MOBIMO_HAS_IMITATION

#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>
#include <mobimo/imitation/recording_info.hpp>

#include <chrono>
#include <memory>

namespace mobimo::cli {
namespace {

namespace im = mobimo::imitation;

nlohmann::json statsJson(const im::mxtp::MxtpStats& s) {
  return {{"packets", s.packets},     {"frames", s.frames},         {"lost", s.lost},
          {"reordered", s.reordered}, {"duplicated", s.duplicated}, {"malformed", s.malformed},
          {"skipped", s.skipped},     {"incomplete", s.incomplete}};
}

}  // namespace

void addMxtpCommand(CLI::App& app, Context& context) {
  // mxtp send / listen
  CLI::App* mxtp = app.add_subcommand("mxtp", "Xsens MXTP network stream over UDP");
  mxtp->require_subcommand(1);
  CLI::App* send = mxtp->add_subcommand(
      "send",
      "Stream a recording as MXTP type-02 datagrams (metadata and scale first), with\n"
      "optional fault injection. Prints the sender's counts with --json.\n"
      "Example: mobimo mxtp send walk.mvnx --to 127.0.0.1:9763 --rate 30 --loss 0.2");
  auto send_file = std::make_shared<std::string>();
  auto to = std::make_shared<std::string>("127.0.0.1:9763");
  auto rate = std::make_shared<double>(30.0);
  auto faults = std::make_shared<im::mxtp::FaultInjection>();
  auto max_frames = std::make_shared<std::int64_t>(-1);
  auto send_json = std::make_shared<bool>(false);
  send->add_option("FILE", *send_file, "recording (.mvnx or .bvh)")->required();
  send->add_option("--to", *to, "destination HOST:PORT")->capture_default_str();
  send->add_option("--rate", *rate, "frames per second (0 = as fast as possible)")
      ->capture_default_str();
  send->add_option("--loss", faults->loss, "probability of dropping a frame")
      ->check(CLI::Range(0.0, 1.0));
  send->add_option("--reorder", faults->reorder, "probability of sending a frame late")
      ->check(CLI::Range(0.0, 1.0));
  send->add_option("--dup", faults->duplicate, "probability of sending a frame twice")
      ->check(CLI::Range(0.0, 1.0));
  send->add_option("--garbage", faults->garbage, "probability of a garbage datagram per frame")
      ->check(CLI::Range(0.0, 1.0));
  send->add_option("--seed", faults->seed, "random seed of the fault injection")
      ->capture_default_str();
  send->add_option("--frames", *max_frames, "send at most this many frames");
  send->add_flag("--json", *send_json, "print one JSON object");
  send->callback([send_file, to, rate, faults, max_frames, send_json, &context] {
    try {
      const auto [host, port] = im::mxtp::parseEndpoint(*to);
      const std::unique_ptr<im::MocapReader> reader = im::openRecording(*send_file);
      im::mxtp::SenderOptions options;
      options.host = host;
      options.port = port;
      options.rate_hz = *rate;
      options.faults = *faults;
      im::mxtp::Sender sender(options);
      const im::mxtp::SenderStats s = im::mxtp::streamRecording(*reader, sender, *max_frames);
      const nlohmann::json result = {
          {"frames", s.frames},       {"datagrams", s.datagrams},   {"lost", s.lost},
          {"reordered", s.reordered}, {"duplicated", s.duplicated}, {"garbage", s.garbage}};
      if (*send_json)
        printJson(result);
      else
        std::cout << "sent " << s.frames << " frames (" << s.datagrams << " datagrams) to " << *to
                  << "\n";
    } catch (const im::MocapError& e) {
      throw InputError(e.what());
    }
    context.exit_code = 0;
  });

  CLI::App* listen = mxtp->add_subcommand(
      "listen",
      "Receive an MXTP stream on 127.0.0.1 and count packets, frames, loss, reordering,\n"
      "duplicates and malformed datagrams. Stops after --frames frames or when no frame\n"
      "arrived for --timeout seconds.\n"
      "Example: mobimo mxtp listen --port 9763 --frames 100 --json");
  auto host = std::make_shared<std::string>("127.0.0.1");
  auto port = std::make_shared<std::uint16_t>(im::mxtp::kDefaultPort);
  auto frames = std::make_shared<std::int64_t>(-1);
  auto timeout = std::make_shared<double>(5.0);
  auto listen_json = std::make_shared<bool>(false);
  listen->add_option("--host", *host, "IPv4 address to bind")->capture_default_str();
  listen->add_option("--port", *port, "UDP port")->capture_default_str();
  listen->add_option("--frames", *frames, "stop after this many frames");
  listen->add_option("--timeout", *timeout, "stop after this many seconds without a frame")
      ->capture_default_str();
  listen->add_flag("--json", *listen_json, "print one JSON object");
  listen->callback([host, port, frames, timeout, listen_json, &context] {
    try {
      im::mxtp::ReceiverOptions options;
      options.host = *host;
      options.port = *port;
      im::mxtp::Receiver receiver(options);
      im::MocapFrame frame;
      std::int64_t received = 0;
      const auto wait = std::chrono::milliseconds(static_cast<long long>(*timeout * 1000.0));
      while (*frames < 0 || received < *frames) {
        if (receiver.receive(frame, wait) == im::mxtp::ReceiveStatus::Timeout) break;
        ++received;
      }
      const nlohmann::json result = statsJson(receiver.stats());
      if (*listen_json)
        printJson(result);
      else
        std::cout << result.dump() << "\n";
    } catch (const im::MocapError& e) {
      throw InputError(e.what());
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_IMITATION
