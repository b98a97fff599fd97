#include "mobimo/bci/study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include <unistd.h>

#include "mobimo/assist/goal_assistant.hpp"
#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/menu.hpp"
#include "mobimo/assist/menu_service.hpp"
#include "mobimo/assist/plan_validator.hpp"

namespace mobimo::bci {
namespace {

using assist::GoalCandidate;
using assist::MenuCommand;

MentalTask taskFor(MenuCommand c) {
  switch (c) {
    case MenuCommand::Up:
      return MentalTask::RightHand;
    case MenuCommand::Down:
      return MentalTask::Feet;
    case MenuCommand::Select:
      return MentalTask::Rotation;
    case MenuCommand::Back:
      return MentalTask::Words;
    case MenuCommand::Rest:
      return MentalTask::Rest;
  }
  return MentalTask::Rest;
}

MenuCommand commandFor(int task) {
  constexpr MenuCommand table[] = {MenuCommand::Up, MenuCommand::Down, MenuCommand::Select,
                                   MenuCommand::Back, MenuCommand::Rest};
  return table[task];
}

const char* commandName(MenuCommand c) {
  switch (c) {
    case MenuCommand::Up:
      return "up";
    case MenuCommand::Down:
      return "down";
    case MenuCommand::Select:
      return "select";
    case MenuCommand::Back:
      return "back";
    case MenuCommand::Rest:
      return "rest";
  }
  return "rest";
}

// the instructed goal holds once the candidate's goal atoms hold (fluent values replaced)
// `model` is built on the scene's problem (it carries the instructed goal); the user's state comes
// from the knowledge base's export, whose object order may differ: atoms are mapped by name
bool achieves(const assist::GoalAssistant& a, const assist::LiftedModel& model,
              const std::vector<int>& to_scene, const GoalCandidate& c) {
  const auto map = [&](assist::GroundAtom g) {
    for (int& x : g.args) x = to_scene[static_cast<std::size_t>(x)];
    return g;
  };
  assist::LiftedModel::State s;
  const auto goal = a.goalAtoms(c);
  const assist::Domain& d = a.domain();
  for (const assist::GroundAtom& g : a.state().atoms()) {
    bool replaced = false;
    for (const assist::GroundAtom& h : goal) {
      if (d.predicates[static_cast<std::size_t>(g.predicate)].is_fluent &&
          h.predicate == g.predicate &&
          std::equal(g.args.begin(), g.args.end() - 1, h.args.begin())) {
        replaced = true;
      }
    }
    if (!replaced) s.insert(map(g));
  }
  for (const assist::GroundAtom& h : goal) s.insert(map(h));
  return model.goalHolds(s);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// One stage of a study task: which finished menus the user accepts.
struct Stage {
  std::function<bool(const GoalCandidate&)> acceptable;
};

}  // namespace

nlohmann::json StudyResult::toJson() const {
  nlohmann::json runs_json = nlohmann::json::array();
  std::vector<double> acc, time, steps, opt, tps;
  int reached = 0;
  for (const StudyRun& r : runs) {
    runs_json.push_back({{"reached", r.reached},
                         {"time_s", r.time_s},
                         {"steps", r.steps},
                         {"minimal_steps", r.minimal_steps},
                         {"correct", r.correct},
                         {"accuracy", r.accuracy()},
                         {"path_optimality", r.pathOptimality()},
                         {"time_per_step_s", r.timePerStep()}});
    reached += r.reached;
    acc.push_back(r.accuracy());
    time.push_back(r.time_s);
    steps.push_back(r.steps);
    opt.push_back(r.pathOptimality());
    tps.push_back(r.timePerStep());
  }
  const auto stat = [](const std::vector<double>& v) {
    return nlohmann::json{{"mean", mean(v)}, {"std", stddev(v)}};
  };
  return {{"goal", goal},
          {"runs", runs_json},
          {"reached", reached},
          {"accuracy", stat(acc)},
          {"time_s", stat(time)},
          {"steps", stat(steps)},
          {"path_optimality", stat(opt)},
          {"time_per_step_s", stat(tps)},
          {"seed_table_6_1",
           {{"accuracy", 0.767},
            {"time_s", 148},
            {"steps", 16.7},
            {"path_optimality", 0.654},
            {"time_per_step_s", 9}}}};
}

StudyResult runStudy(const DenseNet& net, const ModelMeta& meta, const StudyOptions& o) {
  namespace fs = std::filesystem;
  const fs::path dir(o.scene_dir);
  const std::string goal = o.goal;
  if (goal.size() != 2 || goal[0] != 's' || goal[1] < '1' || goal[1] > '5') {
    throw std::invalid_argument("study goal must be s1 .. s5, not '" + goal + "'");
  }
  const assist::Domain domain = assist::loadDomain(dir / "domestic.pddl");
  const assist::Problem problem = assist::loadProblem(dir / ("domestic-" + goal + ".pddl"), domain);
  StudyResult result;
  result.goal = goal;
  const fs::path db_dir = fs::temp_directory_path();
  for (int run = 0; run < o.runs; ++run) {
    // the knowledge base and its goal menu, as `mobimo kb serve` holds them
    const fs::path db = db_dir / ("mobimo_bci_study_" + std::to_string(::getpid()) + "_" +
                                  std::to_string(run) + ".sqlite");
    fs::remove(db);
    assist::KnowledgeBase kb(domain, db, assist::KnowledgeBaseOptions{false});
    kb.importProblem(problem);
    assist::MenuServiceOptions mso;
    mso.plan_when_finished = false;
    std::optional<assist::MenuService> service;
    {
      const assist::KbSnapshot snap = assist::snapshotOf(kb);
      service.emplace(kb.domain(), snap.problem, snap.revision, mso);
    }
    kb.setChangeListener([&](const assist::KbChange& c) { service->applyKbChange(c); });
    // what the user sees (and plans on): a replica driven by the same applied commands
    assist::Problem seen = assist::snapshotOf(kb).problem;
    auto assistant = std::make_unique<assist::GoalAssistant>(kb.domain(), seen);
    const assist::LiftedModel model(domain, problem);
    std::vector<int> to_scene;
    const auto mapObjects = [&] {
      to_scene.clear();
      for (const auto& obj : seen.objects) {
        const auto k = problem.findObject(obj.name);
        if (!k) throw std::logic_error("study: object '" + obj.name + "' is not in the scene");
        to_scene.push_back(*k);
      }
    };
    mapObjects();
    auto menu = std::make_unique<assist::GoalMenu>(*assistant);

    std::vector<Stage> stages;
    const auto reaches = [&](const GoalCandidate& c) {
      return achieves(*assistant, model, to_scene, c);
    };
    if (goal == "s5") {
      // first fill the balloon glass (g2) with red wine, then give it to the friend
      stages.push_back({[&](const GoalCandidate& c) {
        const auto& a = *assistant;
        const auto g2 = a.problem().findObject("g2"), wine = a.problem().findObject("red-wine");
        return a.schemas()[static_cast<std::size_t>(c.schema)].name == "pour" && g2 && wine &&
               a.goalAtoms(c).front().args == std::vector<int>{*g2, *wine};
      }});
      stages.push_back({[&](const GoalCandidate& c) {
        return assistant->schemas()[static_cast<std::size_t>(c.schema)].name == "give" &&
               reaches(c);
      }});
    } else {
      stages.push_back({reaches});
    }

    SynthOptions subject = o.subject;
    subject.session = 1000 + run;  // a new session of the same subject
    EegSynthesizer synth(subject, o.seed * 1000 + static_cast<std::uint64_t>(run));
    OnlineDecoder decoder(net, meta, electrodeNames(), subject.rate_hz, o.preprocess, o.decoder);
    const long step = std::lround(o.decoder.step_s * subject.rate_hz);
    double t = 0.0;
    StudyRun r;
    const auto feed = [&](MentalTask task) {
      const Eigen::MatrixXf eeg = synth.generate(task, step);
      const auto cmds = decoder.feed(eeg, t);
      t += static_cast<double>(step) / subject.rate_hz;
      return cmds;
    };
    // warm up the decoder (filters, standardisation, receptive field) at rest
    for (int k = 0; k < 25; ++k) feed(MentalTask::Rest);
    const double t_start = t;

    bool failed = false;
    for (std::size_t s = 0; s < stages.size() && !failed; ++s) {
      const auto& acceptable = stages[s].acceptable;
      r.minimal_steps += static_cast<int>(menu->shortestCommands(acceptable).size());
      while (true) {
        if (menu->finished()) {
          const auto res = menu->result();
          if (!res.empty() && std::all_of(res.begin(), res.end(), acceptable)) break;
        }
        const auto route = menu->shortestCommands(acceptable);
        if (route.empty() || t - t_start > o.max_run_s) {
          failed = true;
          break;
        }
        const MenuCommand intent = route.front();
        std::vector<DecodedCommand> got;
        if (o.oracle) {
          feed(taskFor(intent));
          got.push_back({t, static_cast<int>(taskFor(intent)), 1.0});
        }
        while (got.empty() && t - t_start <= o.max_run_s) got = feed(taskFor(intent));
        if (got.empty()) {
          failed = true;
          break;
        }
        const MenuCommand decoded = commandFor(got.front().task);
        const nlohmann::json view = service->command(commandName(decoded));
        const bool applied = view.value("applied", false);
        const bool mirrored = menu->command(decoded);
        if (applied != mirrored)
          throw std::logic_error("study: the user's view and the menu service disagree");
        ++r.steps;
        r.correct += decoded == intent;
        for (double rest = 0; rest < o.reaction_s; rest += o.decoder.step_s) feed(MentalTask::Rest);
      }
      if (!failed && s + 1 < stages.size()) {
        // the robot executes the first goal: its effect is written to the knowledge base; the
        // change record updates the service's menu; the GUI returns to the root
        const auto res = menu->result();
        assist::KbPatch patch;
        std::string object;
        for (const assist::GroundAtom& g : assistant->goalAtoms(res.front())) {
          const auto& pred = kb.domain().predicates[static_cast<std::size_t>(g.predicate)];
          if (pred.is_fluent && g.args.size() == 2) {
            object = seen.objects[static_cast<std::size_t>(g.args[0])].name;
            patch.attributes.emplace_back(pred.name,
                                          seen.objects[static_cast<std::size_t>(g.args[1])].name);
          }
        }
        if (object.empty())
          throw std::logic_error("study: the first goal has no unary fluent effect");
        kb.patch(object, patch);
        const assist::KbSnapshot snap = assist::snapshotOf(kb);
        service->resync(snap.problem, snap.revision);
        menu.reset();
        assistant.reset();
        seen = snap.problem;
        assistant = std::make_unique<assist::GoalAssistant>(kb.domain(), seen);
        mapObjects();
        menu = std::make_unique<assist::GoalMenu>(*assistant);
      }
    }
    r.reached = !failed;
    r.time_s = t - t_start;
    result.runs.push_back(r);
    kb.setChangeListener(nullptr);
    fs::remove(db);
    fs::remove(db.string() + "-wal");
    fs::remove(db.string() + "-shm");
  }
  return result;
}

}  // namespace mobimo::bci
