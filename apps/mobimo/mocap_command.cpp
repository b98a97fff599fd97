// mobimo mocap info: what a motion-capture file holds and how its skeleton was mapped.
#include "cli.hpp"

#ifdef MOBIMO_HAS_IMITATION

#include <mobimo/imitation/recording_info.hpp>

#include <memory>

namespace mobimo::cli {

namespace im = mobimo::imitation;

void addMocapCommand(CLI::App& app, Context& context) {
  CLI::App* mocap = app.add_subcommand("mocap", "Motion-capture recordings (MVNX, BVH)");
  mocap->require_subcommand(1);
  CLI::App* info = mocap->add_subcommand(
      "info",
      "Format, frame count, rate, segments, T-pose, and how the skeleton maps onto the body\n"
      "parts the imitation uses. BVH: the naming convention is detected (CMU, CMU MotionBuilder,\n"
      "Mixamo, Xsens MVN, OptiTrack Motive, Rokoko, LAFAN1, game engine/Unreal, MakeHuman,\n"
      "Blender Rigify, biped; a prefix shared by all joints is ignored), else the body parts are\n"
      "found from the skeleton's structure (\"convention\": \"structure\"). A skeleton neither\n"
      "explains is refused (exit 2) with the conventions tried and the names each missed.\n"
      "Examples: mobimo mocap info walk.bvh --json\n"
      "          mobimo mocap info odd.bvh --mapping my_rig.yaml   (config/mocap/*.yaml format)");
  auto file = std::make_shared<std::string>();
  auto options = std::make_shared<im::RecordingOptions>();
  auto json = std::make_shared<bool>(false);
  info->add_option("FILE", *file, "recording (.mvnx or .bvh)")->required();
  info->add_option("--mapping", options->mapping_file,
                   "BVH joint mapping file (config/mocap/*.yaml format)");
  info->add_option("--unit", options->meters_per_unit,
                   "BVH length unit in metres (e.g. 0.01 for cm; default: detected)");
  info->add_flag("--json", *json, "print one JSON object");
  info->callback([file, options, json, &context] {
    im::RecordingInfo result;
    try {
      result = im::describeRecording(*file, *options);
    } catch (const im::MocapError& e) {
      throw InputError(e.what());
    }
    if (*json) {
      printJson(im::toJson(result));
    } else {
      std::cout << *file << ": " << im::formatName(result.format) << ", " << result.frames
                << " frames at " << result.rate_hz << " Hz (" << result.duration_s << " s), "
                << result.segments << " segments" << (result.has_tpose ? ", reference pose" : "")
                << ", convention " << result.convention << "\n";
      for (std::size_t p = 0; p < im::kBodyPartCount; ++p)
        std::cout << "  " << im::bodyPartName(static_cast<im::BodyPart>(p)) << ": "
                  << (result.body_parts[p].empty() ? "-" : result.body_parts[p]) << "\n";
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_IMITATION
