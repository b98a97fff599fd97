#pragma once
// Random problems of the domestic domain (scenes/assist/domestic.pddl), after the seed's random
// scenario generator (Section 6.6.4): the five rooms with their furniture, plus furniture, vessels
// and flowers spawned at random locations, with a goal taken from the study tasks S1-S5.
#include <cstdint>
#include <string>

namespace mobimo::assist {

/// The seed's study tasks as goals.
enum class DomesticGoal {
  S1,  ///< move the robot to the garden
  S2,  ///< drink beer using a beer-mug
  S3,  ///< arrange a red flower in a red vase
  S4,  ///< place a red rose on the couch table
  S5,  ///< give a balloon glass with red wine to the friend
};

struct DomesticGeneratorOptions {
  int objects = 50;  ///< number of problem objects (furniture, vessels, flowers), >= 20
  std::uint64_t seed = 1;
  DomesticGoal goal = DomesticGoal::S5;
};

/// PDDL text of a random problem for the domain `domestic`. The same options always give the
/// same text. Throws std::invalid_argument when objects < 20.
std::string generateDomesticProblem(const DomesticGeneratorOptions& options);

/// Parses "s1".."s5" (case-insensitive); throws std::invalid_argument otherwise.
DomesticGoal parseDomesticGoal(const std::string& name);

}  // namespace mobimo::assist
