// mobimo: motion imitation and motion generation for mobile robots (command-line interface).
#include "cli.hpp"

#include <exception>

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
#endif
#ifdef MOBIMO_HAS_IMITATION
  mobimo::cli::addMocapCommand(app, context);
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
  } catch (const mobimo::cli::InputError& e) {
    std::cerr << "mobimo: " << e.what() << std::endl;
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "mobimo: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    // Errors in input files (models, scenes, maps) carry their own message; all are bad input.
    std::cerr << "mobimo: " << e.what() << std::endl;
    return 2;
  }
  return context.exit_code;
}
