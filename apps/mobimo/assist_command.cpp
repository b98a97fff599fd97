// `mobimo assist generate|menu|bench`: thin over assist (domestic_generator, menu_session,
// domestic_bench). `assist experiment` is added by executor_command.cpp.
#ifdef MOBIMO_HAS_ASSIST

#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mobimo/assist/domestic_bench.hpp"
#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/menu_session.hpp"

namespace mobimo::cli {

namespace {

namespace assist = mobimo::assist;

struct GenerateArgs {
  int objects = 50;
  std::uint64_t seed = 1;
  std::string goal = "s5";
  std::string out;
};

struct MenuArgs {
  std::string domain;
  std::string problem;
  bool json = false;
};

struct BenchArgs {
  std::string domain = "scenes/assist/domestic.pddl";
  assist::DomesticBenchOptions options;
  std::string search = "gbfs";
  bool json = false;
};

int runGenerate(const GenerateArgs& a) {
  assist::DomesticGeneratorOptions options;
  options.objects = a.objects;
  options.seed = a.seed;
  options.goal = assist::parseDomesticGoal(a.goal);
  const std::string text = assist::generateDomesticProblem(options);
  if (a.out.empty()) {
    std::cout << text;
  } else {
    std::ofstream out(a.out, std::ios::binary);
    if (!out) throw InputError("cannot write file '" + a.out + "'");
    out << text;
  }
  return 0;
}

// Raw keys (no echo, no line buffering) while alive, when stdin is a terminal.
class RawTerminal {
 public:
  RawTerminal() : tty_(isatty(STDIN_FILENO) != 0) {
    if (!tty_) return;
    tcgetattr(STDIN_FILENO, &saved_);
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    tcsetattr(STDIN_FILENO, TCSANOW, &raw);
  }
  ~RawTerminal() {
    if (tty_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;
  bool tty() const { return tty_; }

 private:
  bool tty_;
  termios saved_{};
};

int runMenu(const MenuArgs& a) {
  requireInputFile(a.domain);
  requireInputFile(a.problem);
  const assist::Domain domain = assist::loadDomain(a.domain);
  const assist::Problem problem = assist::loadProblem(a.problem, domain);
  assist::GoalAssistant assistant(domain, problem);
  assist::GoalMenu menu(assistant);
  assist::MenuSessionResult r;
  {
    const RawTerminal terminal;
    if (terminal.tty()) {
      std::cerr << "arrows or w/s: move, enter: select, backspace: back, space: rest, q: quit\n";
    }
    bool first = true;
    r = assist::runMenuSession(
        assistant, menu,
        [&] {
          return terminal.tty() ? assist::readMenuKey([] { return std::getchar(); })
                                : assist::readMenuWord(std::cin, std::cerr);
        },
        [&](const assist::GoalMenu& m) {
          if (!a.json) std::cerr << (first ? "" : "\n") << m.render();
          first = false;
        });
  }
  if (a.json) {
    printJson(assist::toJson(r));
  } else if (!r.finished) {
    std::cout << "no goal chosen\n";
  } else {
    std::cout << "goal: " << r.goal << "\n";
    for (const auto& g : r.goals) std::cout << "  " << g << "\n";
    std::cout << (r.plan.status == assist::SearchStatus::Solved ? "plan:" : "no plan found")
              << "\n";
    for (const auto& step : r.plan.plan) std::cout << step << "\n";
  }
  return r.finished && r.plan.status == assist::SearchStatus::Solved ? 0 : 1;
}

int runBench(BenchArgs a) {
  requireInputFile(a.domain);
  a.options.search = assist::parseSearchAlgorithm(a.search);
  const assist::Domain domain = assist::loadDomain(a.domain);
  const assist::DomesticBenchResult r = assist::benchDomestic(domain, a.options);
  if (a.json) {
    printJson(assist::toJson(r));
  } else {
    for (const auto& s : r.sizes) std::cout << assist::summaryLine(s, a.options.repeat) << "\n";
  }
  return r.all_solved ? 0 : 1;
}

}  // namespace

void addAssistCommand(CLI::App& app, Context& context) {
  CLI::App* group = app.add_subcommand("assist", "Service assistant: problem generator, bench");
  group->require_subcommand(1);

  auto g = std::make_shared<GenerateArgs>();
  CLI::App* generate =
      group->add_subcommand("generate", "Write a random problem of the domestic domain");
  generate->add_option("--objects", g->objects, "number of objects (>= 20)")->capture_default_str();
  generate->add_option("--seed", g->seed, "random seed")->capture_default_str();
  generate->add_option("--goal", g->goal, "study task s1..s5")->capture_default_str();
  generate->add_option("--out", g->out, "output file (default: stdout)");
  generate->callback([g, &context] { context.exit_code = runGenerate(*g); });

  auto m = std::make_shared<MenuArgs>();
  CLI::App* menu = group->add_subcommand(
      "menu", "Goal formulation menu driven by up/down/select/back/rest; prints goal and plan");
  menu->add_option("--domain", m->domain, "domain file")->required();
  menu->add_option("--problem", m->problem, "problem file")->required();
  menu->add_flag("--json", m->json, "print {finished, steps, goal, goals, plan, ...}");
  menu->callback([m, &context] { context.exit_code = runMenu(*m); });

  auto b = std::make_shared<BenchArgs>();
  CLI::App* bench = group->add_subcommand(
      "bench",
      "Time the goal menu and planning on generated problems of growing size.\n"
      "Per size: root_ms (relaxed exploration + goal candidates + root menu, from a new state),\n"
      "refine_ms_max (the slowest select while refining every action), plan_ms (parse + plan the\n"
      "study goal); process CPU ms, medians over --repeat runs. Goals at 1000 objects: root <= "
      "50,\n"
      "refine <= 20, plan <= 1000.");
  bench->add_option("--domain", b->domain, "domain file")->capture_default_str();
  bench->add_option("--objects", b->options.objects, "sizes, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  bench->add_option("--seed", b->options.seed, "random seed")->capture_default_str();
  bench->add_option("--goal", b->options.goal, "study task s1..s5")->capture_default_str();
  bench->add_option("--search", b->search, assist::searchAlgorithmHelp())->capture_default_str();
  bench->add_option("--time-limit", b->options.time_limit_s, "planning budget [s] per run")
      ->capture_default_str();
  bench
      ->add_option("--repeat", b->options.repeat,
                   "runs per size; times are CPU medians (planning: at most 3 runs)")
      ->capture_default_str();
  bench->add_flag("--json", b->json,
                  "print {sizes:[{objects, root_ms, refine_ms_max, plan_ms, ...}]}");
  bench->callback([b, &context] { context.exit_code = runBench(*b); });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_ASSIST
