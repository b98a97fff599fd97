#pragma once
// Shared pieces of the CLI: command registration, JSON output, input errors.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace mobimo::cli {

/// Bad input from the user: exit code 2 and this one-line message (naming file and line).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Each command group adds its subcommands to `app`; the callback it installs does the work
/// and stores its exit code in `exit_code`.
struct Context {
  int exit_code = 0;
};

/// Print exactly one JSON object on stdout (the --json contract).
inline void printJson(const nlohmann::json& object) {
  std::cout << object.dump(2) << std::endl;
}

/// Throws InputError("cannot open file 'PATH'") unless `path` is a regular file.
inline void requireInputFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("cannot open file '" + path + "'");
}

/// Throws InputError("OPTION must be a positive number of seconds") unless `seconds` is.
inline void requirePositiveSeconds(double seconds, const std::string& option) {
  if (!std::isfinite(seconds) || seconds <= 0) {
    throw InputError(option + " must be a positive number of seconds");
  }
}

/// Adds the subcommand `name` to `group`; its callback runs `run(*args)` into the exit code.
template <class Args>
CLI::App* addRunCommand(CLI::App* group, const std::string& name, const std::string& help,
                        const std::shared_ptr<Args>& args, Context& context,
                        int (*run)(const Args&)) {
  CLI::App* c = group->add_subcommand(name, help);
  c->callback([args, &context, run] { context.exit_code = run(*args); });
  return c;
}

// Command groups, one file each (apps/mobimo/<group>_command.cpp).
void addModelCommand(CLI::App& app, Context& context);
void addBenchCommand(CLI::App& app, Context& context);
#ifdef MOBIMO_HAS_ASSIST
void addPddlCommand(CLI::App& app, Context& context);
void addAssistCommand(CLI::App& app, Context& context);     // `assist generate|menu|bench`
void addPddlBenchCommand(CLI::App& app, Context& context);  // `pddl bench|bench-domestic`
#endif
#ifdef MOBIMO_HAS_IMITATION
void addMocapCommand(CLI::App& app, Context& context);
void addMxtpCommand(CLI::App& app, Context& context);
void addReplayCommand(CLI::App& app, Context& context);
#endif
#if defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_IMITATE_COMMAND)
void addImitateCommand(CLI::App& app, Context& context);
#endif
#ifdef MOBIMO_HAS_PLAN
void addPlanCommand(CLI::App& app, Context& context);
#endif
#if defined(MOBIMO_HAS_PLAN) && defined(MOBIMO_HAS_BENCH_PLAN_COMMAND)
void addBenchPlanCommand(CLI::App& app, Context& context);
#endif
#ifdef MOBIMO_HAS_PLAN
void addCollisionCommands(CLI::App& app,
                          Context& context);  // `collision spheres`, `bench collision`
#endif
#if defined(MOBIMO_HAS_MOTOR) && defined(MOBIMO_HAS_MOTOR_COMMAND)
void addMotorCommand(CLI::App& app, Context& context);
#endif
#ifdef MOBIMO_HAS_REACH
void addReachCommand(CLI::App& app, Context& context);
void addReachStanceCommands(CLI::App& reach, Context& context);  // `reach stance|eval`
#endif
#if defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_BENCH_IMITATION_COMMAND)
void addBenchImitationCommand(CLI::App& app, Context& context);  // `bench imitation`
#endif
#if defined(MOBIMO_HAS_ASSIST) && defined(MOBIMO_HAS_KB_COMMAND)
void addKbCommand(CLI::App& app, Context& context);
#endif
#if defined(MOBIMO_HAS_WORLD) && defined(MOBIMO_HAS_WORLD_COMMAND)
void addWorldCommand(CLI::App& app, Context& context);  // `world map|info`
#endif
#if defined(MOBIMO_HAS_NAV) && defined(MOBIMO_HAS_NAV_COMMAND)
void addNavCommand(CLI::App& app, Context& context);  // `nav plan|run|bench`
#endif
#if defined(MOBIMO_HAS_MANIP) && defined(MOBIMO_HAS_MANIP_COMMAND)
void addManipCommand(CLI::App& app, Context& context);  // `ptrm build|bench`, `manip run`
#endif
#if defined(MOBIMO_HAS_BCI) && defined(MOBIMO_HAS_BCI_COMMAND)
void addBciCommand(CLI::App& app, Context& context);  // `bci info|synth|train|decode|bench|study`
void addBciOnlineCommands(CLI::App& bci, Context& context);  // `bci decode|bench|study`
#endif
#if defined(MOBIMO_HAS_PLAN) && defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_VIEW_COMMAND)
void addViewCommand(CLI::App& app, Context& context);  // `view FILE`: outputs in 3-D in the browser
#endif
#if defined(MOBIMO_HAS_ASSIST) && defined(MOBIMO_HAS_EXECUTOR_COMMAND)
void addExecutorCommand(CLI::App& app, Context& context);  // `assist experiment`, after `assist`
#endif

}  // namespace mobimo::cli
