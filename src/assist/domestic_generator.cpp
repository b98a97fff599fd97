// Random domestic problems (see domestic_generator.hpp).
#include "mobimo/assist/domestic_generator.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace mobimo::assist {

namespace {

constexpr std::array<std::string_view, 5> kRooms = {"kitchen", "living-room", "pantry", "bathroom",
                                                    "garden"};
constexpr std::array<std::string_view, 7> kDrinks = {
    "water", "lemonade", "apple-juice", "orange-juice", "beer", "red-wine", "white-wine"};
constexpr std::array<std::string_view, 5> kColors = {"red", "white", "yellow", "green", "blue"};
constexpr std::array<std::string_view, 4> kShapes = {"cylinder", "balloon", "beer-mug",
                                                     "white-wine-glass"};

struct Thing {
  std::string name;
  std::string type;
  std::string position;
  std::string content;  // empty: none
  std::string color;
  std::string shape;
};

}  // namespace

DomesticGoal parseDomesticGoal(const std::string& name) {
  std::string s;
  for (const char c : name)
    s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (s == "s1") return DomesticGoal::S1;
  if (s == "s2") return DomesticGoal::S2;
  if (s == "s3") return DomesticGoal::S3;
  if (s == "s4") return DomesticGoal::S4;
  if (s == "s5") return DomesticGoal::S5;
  throw std::invalid_argument("unknown goal '" + name + "' (expected s1..s5)");
}

std::string generateDomesticProblem(const DomesticGeneratorOptions& options) {
  if (options.objects < 20) {
    throw std::invalid_argument("the domestic generator needs at least 20 objects, given " +
                                std::to_string(options.objects));
  }
  std::mt19937_64 rng(options.seed);
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
  auto chance = [&](int percent) { return static_cast<int>(rng() % 100) < percent; };

  // furniture: the seed's six pieces, then more spread over the rooms (one per 25 objects)
  std::vector<Thing> furniture = {{"dining-table", "table", "kitchen", "", "", ""},
                                  {"couch-table", "table", "living-room", "", "", ""},
                                  {"shelf-left", "shelf", "pantry", "", "", ""},
                                  {"shelf-right", "shelf", "pantry", "", "", ""},
                                  {"bathroom-shelf", "shelf", "bathroom", "", "", ""},
                                  {"flowerbed", "flowerbed", "garden", "", "", ""}};
  const int extra_furniture = options.objects / 25;
  for (int i = 0; i < extra_furniture; ++i) {
    const bool table = chance(50);
    furniture.push_back({(table ? "table" : "shelf") + std::to_string(i + 1),
                         table ? "table" : "shelf", std::string(kRooms[pick(4)]), "", "", ""});
  }
  auto indoor = [&] {
    // any furniture except the flowerbed (index 5)
    std::size_t k = pick(furniture.size() - 1);
    if (k >= 5) ++k;
    return furniture[k].name;
  };

  std::vector<Thing> things;
  int counter = 0;
  auto name = [&](const char* prefix) { return prefix + std::to_string(++counter); };
  // a few fixed objects keep every study task solvable whatever the seed
  things.push_back({name("b"), "bottle", indoor(), "red-wine", "", ""});
  things.push_back({name("b"), "bottle", indoor(), "beer", "", ""});
  things.push_back({name("g"), "glass", indoor(), "", "", "balloon"});
  things.push_back({name("g"), "glass", indoor(), "", "", "beer-mug"});
  things.push_back({name("v"), "vase", indoor(), "", "red", ""});
  things.push_back({name("r"), "rose", "flowerbed", "", "red", ""});
  std::vector<std::size_t> vases = {4};
  const int remaining =
      options.objects - static_cast<int>(furniture.size()) - static_cast<int>(things.size());
  std::vector<Thing> flowers;
  for (int i = 0; i < remaining; ++i) {
    const int kind = static_cast<int>(rng() % 100);
    if (kind < 20) {
      things.push_back(
          {name("b"), "bottle", indoor(), std::string(kDrinks[pick(kDrinks.size())]), "", ""});
    } else if (kind < 35) {
      things.push_back({name("c"), "cup", indoor(),
                        chance(50) ? std::string(kDrinks[pick(kDrinks.size())]) : "",
                        std::string(kColors[pick(kColors.size())]), ""});
    } else if (kind < 55) {
      things.push_back({name("g"), "glass", indoor(),
                        chance(50) ? std::string(kDrinks[pick(kDrinks.size())]) : "", "",
                        std::string(kShapes[pick(kShapes.size())])});
    } else if (kind < 65) {
      vases.push_back(things.size());
      things.push_back(
          {name("v"), "vase", indoor(), "", std::string(kColors[pick(kColors.size())]), ""});
    } else {
      static constexpr std::array<const char*, 3> kinds = {"rose", "tulip", "sunflower"};
      const std::size_t k = pick(3);
      const char* color =
          k == 2 ? "yellow" : std::array<const char*, 3>{"red", "white", "yellow"}[pick(3)];
      flowers.push_back({name(k == 0 ? "r" : (k == 1 ? "t" : "s")), kinds[k], "", "", color, ""});
    }
  }
  for (Thing& f : flowers) {
    const int where = static_cast<int>(rng() % 100);
    if (where < 50) {
      f.position = "flowerbed";
    } else if (where < 80) {
      f.position = things[vases[pick(vases.size())]].name;
    } else {
      f.position = indoor();
    }
    things.push_back(std::move(f));
  }

  std::ostringstream out;
  out << "; Random domestic problem: " << options.objects << " objects, seed " << options.seed
      << " (mobimo assist generate).\n";
  out << "(define (problem domestic-n" << options.objects << "-s" << options.seed << ")\n";
  out << "  (:domain domestic)\n  (:objects\n";
  for (const Thing& f : furniture) out << "    " << f.name << " - " << f.type << "\n";
  for (const Thing& t : things) out << "    " << t.name << " - " << t.type << "\n";
  out << "  )\n  (:init\n";
  out << "    (connected kitchen living-room) (connected living-room kitchen)\n"
         "    (connected living-room pantry) (connected pantry living-room)\n"
         "    (connected living-room bathroom) (connected bathroom living-room)\n"
         "    (connected living-room garden) (connected garden living-room)\n"
         "    (connected kitchen garden) (connected garden kitchen)\n";
  out << "    (= (in-room omnirob) " << kRooms[pick(4)] << ") (arm-empty omnirob)\n";
  out << "    (= (in-room me) living-room) (= (in-room friend) garden)\n";
  for (const Thing& f : furniture)
    out << "    (= (in-room " << f.name << ") " << f.position << ")\n";
  for (const Thing& t : things) {
    out << "    (= (position " << t.name << ") " << t.position << ")";
    if (!t.content.empty()) out << " (= (content " << t.name << ") " << t.content << ")";
    if (!t.color.empty()) out << " (= (color " << t.name << ") " << t.color << ")";
    if (!t.shape.empty()) out << " (= (shape " << t.name << ") " << t.shape << ")";
    out << "\n";
  }
  out << "  )\n  (:goal ";
  switch (options.goal) {
    case DomesticGoal::S1:
      out << "(= (in-room omnirob) garden)";
      break;
    case DomesticGoal::S2:
      out << "(exists (?g - glass) (and (= (shape ?g) beer-mug) (drank me beer ?g)))";
      break;
    case DomesticGoal::S3:
      out << "(exists (?f - flower ?v - vase)\n"
             "           (and (= (color ?f) red) (= (color ?v) red) (= (position ?f) ?v)))";
      break;
    case DomesticGoal::S4:
      out << "(exists (?f - rose) (and (= (color ?f) red) (= (position ?f) couch-table)))";
      break;
    case DomesticGoal::S5:
      out << "(exists (?g - glass)\n"
             "           (and (= (shape ?g) balloon) (= (content ?g) red-wine) (= (position ?g) "
             "friend)))";
      break;
  }
  out << ")\n  (:metric minimize (total-cost)))\n";
  return out.str();
}

}  // namespace mobimo::assist
