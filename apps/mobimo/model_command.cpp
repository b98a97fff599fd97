// mobimo model info: what a robot description contains, as our Model sees it.
#include "cli.hpp"

#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>

#include <cmath>
#include <iomanip>

namespace mobimo::cli {
namespace {

nlohmann::json limitValue(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json describeModel(const core::Model& model, const core::SemanticDescription& srdf) {
  nlohmann::json joints = nlohmann::json::array();
  for (size_t b = 1; b < model.bodies.size(); ++b) {
    const core::Body& body = model.bodies[b];
    const auto v = static_cast<size_t>(body.variable);
    nlohmann::json joint = {
        {"name", body.joint_name},
        {"type", body.type == core::JointType::Prismatic ? "prismatic" : "revolute"},
        {"variable", model.variable_names[v]},
        {"lower", limitValue(model.lower_limits[body.variable])},
        {"upper", limitValue(model.upper_limits[body.variable])},
        {"velocity", model.velocity_limits[body.variable]},
        {"effort", model.effort_limits[body.variable]}};
    if (model.variable_names[v] != body.joint_name)
      joint["mimic"] = {{"joint", model.variable_names[v]},
                        {"multiplier", body.multiplier},
                        {"offset", body.offset}};
    joints.push_back(joint);
  }
  nlohmann::json links = nlohmann::json::array();
  nlohmann::json frames = nlohmann::json::array();
  for (const core::Frame& frame : model.frames) {
    links.push_back(frame.name);
    const core::Body& body = model.bodies[static_cast<size_t>(frame.body)];
    frames.push_back({{"name", frame.name},
                      {"parent_joint", frame.parent_joint},
                      {"moved_by", body.joint_name.empty() ? nlohmann::json(nullptr)
                                                           : nlohmann::json(body.joint_name)}});
  }
  nlohmann::json groups = nlohmann::json::array();
  for (const core::ChainGroup& g : srdf.groups)
    groups.push_back({{"name", g.name}, {"base_link", g.base_link}, {"tip_link", g.tip_link}});
  nlohmann::json soles = nlohmann::json::array();
  for (const core::SoleRectangle& s : srdf.soles) soles.push_back(s.link);
  return {{"name", model.name},
          {"dof", model.nq},
          {"joints", joints},
          {"links", links},
          {"total_mass_kg", model.total_mass},
          {"frames", frames},
          {"mimic_joints", model.mimic_joints},
          {"moving_bodies", model.bodies.size() - 1},
          {"groups", groups},
          {"soles", soles},
          {"disabled_collision_pairs", srdf.disabled_collisions.size()}};
}

void printModel(const nlohmann::json& info) {
  std::cout << "robot " << info["name"].get<std::string>() << ": " << info["dof"] << " DOF, "
            << info["links"].size() << " links, " << info["joints"].size()
            << " moving joints, total mass " << std::setprecision(6)
            << info["total_mass_kg"].get<double>() << " kg\n";
  std::cout << std::left << std::setw(18) << "joint" << std::setw(11) << "type" << std::setw(12)
            << "lower" << std::setw(12) << "upper"
            << "note\n";
  for (const auto& joint : info["joints"]) {
    const auto bound = [](const nlohmann::json& v) {
      return v.is_null() ? std::string("-") : std::to_string(v.get<double>()).substr(0, 9);
    };
    std::cout << std::setw(18) << joint["name"].get<std::string>() << std::setw(11)
              << joint["type"].get<std::string>() << std::setw(12) << bound(joint["lower"])
              << std::setw(12) << bound(joint["upper"])
              << (joint.contains("mimic") ? "mimics " + joint["mimic"]["joint"].get<std::string>()
                                          : std::string())
              << "\n";
  }
  for (const auto& group : info["groups"])
    std::cout << "chain " << group["name"].get<std::string>() << ": "
              << group["base_link"].get<std::string>() << " -> "
              << group["tip_link"].get<std::string>() << "\n";
}

}  // namespace

void addModelCommand(CLI::App& app, Context& context) {
  CLI::App* model = app.add_subcommand("model", "Inspect robot descriptions (URDF + SRDF)");
  model->require_subcommand(1);
  CLI::App* info = model->add_subcommand(
      "info",
      "Joints, links, frames, DOF and total mass of a URDF as mobimo's Model reads it\n"
      "(fixed joints folded, mimic joints resolved). The SRDF beside it (same name, .srdf)\n"
      "adds named chains, soles and disabled collision pairs.\n"
      "Example: mobimo model info models/nao.urdf --json");
  auto urdf = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  info->add_option("FILE", *urdf, "URDF file")->required();
  info->add_flag("--json", *json, "print one JSON object");
  info->callback([urdf, json, &context] {
    const core::Model loaded = core::buildModelFromUrdfFile(*urdf);
    const core::SemanticDescription srdf = core::loadSemanticDescriptionFor(*urdf);
    const nlohmann::json description = describeModel(loaded, srdf);
    if (*json)
      printJson(description);
    else
      printModel(description);
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
