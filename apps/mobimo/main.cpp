// mobimo: motion imitation and motion generation for mobile robots (command-line interface).
#include "cli.hpp"

#include <exception>
#include <string>

namespace {

// The message of a bad-input error as one line: the contract is one stderr line per bad file,
// and some library messages (yaml-cpp, urdfdom) span several.
std::string oneLine(const char* message) {
  std::string text(message);
  for (std::size_t at = text.find_first_of("\r\n"); at != std::string::npos;
       at = text.find_first_of("\r\n", at)) {
    const std::size_t end = text.find_first_not_of("\r\n\t ", at);
    text.replace(at, (end == std::string::npos ? text.size() : end) - at, "; ");
  }
  while (text.size() >= 2 && text.compare(text.size() - 2, 2, "; ") == 0)
    text.resize(text.size() - 2);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mobimo: motion imitation and motion generation for mobile robots.\n"
      "Every command has --help; commands that compute accept --json (one JSON object on\n"
      "stdout, logs on stderr). Exit code 0 on success, 2 on bad input."};
  app.require_subcommand(1);
  mobimo::cli::Context context;
  mobimo::cli::addModelCommand(app, context);
  mobimo::cli::addBenchCommand(app, context);
#ifdef MOBIMO_HAS_ASSIST
  mobimo::cli::addPddlCommand(app, context);
  mobimo::cli::addPddlBenchCommand(app, context);  // extends the `pddl` group
  mobimo::cli::addAssistCommand(app, context);
#endif
#ifdef MOBIMO_HAS_IMITATION
  mobimo::cli::addMocapCommand(app, context);
  mobimo::cli::addMxtpCommand(app, context);
  mobimo::cli::addReplayCommand(app, context);
#endif
#if defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_IMITATE_COMMAND)
  mobimo::cli::addImitateCommand(app, context);
#endif
#ifdef MOBIMO_HAS_PLAN
  mobimo::cli::addPlanCommand(app, context);
#endif
#if defined(MOBIMO_HAS_PLAN) && defined(MOBIMO_HAS_BENCH_PLAN_COMMAND)
  mobimo::cli::addBenchPlanCommand(app, context);  // adds `bench plan` to the bench group
#endif
#ifdef MOBIMO_HAS_PLAN
  mobimo::cli::addCollisionCommands(app, context);  // `collision spheres`, `bench collision`
#endif
#if defined(MOBIMO_HAS_MOTOR) && defined(MOBIMO_HAS_MOTOR_COMMAND)
  mobimo::cli::addMotorCommand(app, context);
#endif
#ifdef MOBIMO_HAS_REACH
  mobimo::cli::addReachCommand(app, context);
#endif
#if defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_BENCH_IMITATION_COMMAND)
  mobimo::cli::addBenchImitationCommand(app, context);  // adds `bench imitation`
#endif
#if defined(MOBIMO_HAS_ASSIST) && defined(MOBIMO_HAS_KB_COMMAND)
  mobimo::cli::addKbCommand(app, context);
#endif
#if defined(MOBIMO_HAS_WORLD) && defined(MOBIMO_HAS_WORLD_COMMAND)
  mobimo::cli::addWorldCommand(app, context);
#endif
#if defined(MOBIMO_HAS_NAV) && defined(MOBIMO_HAS_NAV_COMMAND)
  mobimo::cli::addNavCommand(app, context);
#endif
#if defined(MOBIMO_HAS_MANIP) && defined(MOBIMO_HAS_MANIP_COMMAND)
  mobimo::cli::addManipCommand(app, context);
#endif
#if defined(MOBIMO_HAS_BCI) && defined(MOBIMO_HAS_BCI_COMMAND)
  mobimo::cli::addBciCommand(app, context);
#endif
#if defined(MOBIMO_HAS_PLAN) && defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_VIEW_COMMAND)
  mobimo::cli::addViewCommand(app, context);
#endif
#if defined(MOBIMO_HAS_ASSIST) && defined(MOBIMO_HAS_EXECUTOR_COMMAND)
  mobimo::cli::addExecutorCommand(app, context);  // extends the `assist` group
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    // Input errors (InputError, std::invalid_argument) and errors in input files (models,
    // scenes, maps) carry their own message; all are bad input, reported on one line.
    std::cerr << "mobimo: " << oneLine(e.what()) << std::endl;
    return 2;
  }
  return context.exit_code;
}
