// World files: the shipped worlds load with the knowledge base's names; bad input names the line.
#include <mobimo/world/world.hpp>
#include <mobimo/world/world_state.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace mw = mobimo::world;

namespace {
std::string repo(const std::string& p) {
  return std::string(MOBIMO_SOURCE_DIR) + "/" + p;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kMinimal = R"(name: tiny
bounds: {min: [0, 0], max: [4, 3]}
rooms:
  - {name: room, polygon: [[0, 0], [4, 0], [4, 3], [0, 3]]}
furniture:
  - {name: table, type: table, room: room, pose: [2, 2, 0], size: [1.0, 0.6, 0.7]}
robot: {room: room, pose: [1, 1, 0], travel_pose: [0, 0, 0, 0, 0, 0, 0]}
objects:
  - {name: c1, type: cup, on: table, xy: [2.2, 2.1], geometry: {type: cylinder, radius: 0.04, length: 0.1}}
)";

std::string errorOf(const std::string& text) {
  try {
    mw::parseWorld(text, "w.yaml", ".", MOBIMO_SOURCE_DIR);
  } catch (const mw::WorldError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(WorldFile, MinimalWorldPlacesTheCupOnTheTable) {
  const mw::WorldDescription w = mw::parseWorld(kMinimal, "w.yaml", ".", MOBIMO_SOURCE_DIR);
  ASSERT_EQ(w.objects.size(), 1u);
  EXPECT_EQ(w.objects[0].surface, "top");
  EXPECT_NEAR(w.objects[0].position.z(), 0.7 + 0.05, 1e-12);  // table top + half the cup
  EXPECT_EQ(w.furniture[0].parts.size(), 1u);
  EXPECT_EQ(w.robot.name, "omnirob");
}

// Every object, furniture, person and room of the S1-S5 problems is in the apartment, with the
// same type, holder and attributes the PDDL problem gives.
TEST(WorldFile, ApartmentMatchesTheKnowledgeBase) {
  const mw::WorldDescription w = mw::loadWorld(repo("worlds/apartment.yaml"), MOBIMO_SOURCE_DIR);
  const std::string problem = readFile(repo("scenes/assist/domestic-s1.pddl"));
  ASSERT_NE(problem.find("(:goal"), std::string::npos);
  const std::string pddl = problem.substr(0, problem.find("(:goal"));  // the initial state
  // (= (position X) H)
  const std::regex position(R"(\(= \(position ([a-z0-9-]+)\) ([a-z0-9-]+)\))");
  int checked = 0;
  for (auto it = std::sregex_iterator(pddl.begin(), pddl.end(), position);
       it != std::sregex_iterator(); ++it) {
    const mw::Object* o = w.findObject((*it)[1].str());
    ASSERT_NE(o, nullptr) << (*it)[1];
    EXPECT_EQ(o->on, (*it)[2].str()) << o->name;
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(w.objects.size()));
  const std::regex attribute(R"(\(= \((content|color|shape) ([a-z0-9-]+)\) ([a-z0-9-]+)\))");
  for (auto it = std::sregex_iterator(pddl.begin(), pddl.end(), attribute);
       it != std::sregex_iterator(); ++it) {
    const mw::Object* o = w.findObject((*it)[2].str());
    ASSERT_NE(o, nullptr) << (*it)[2];
    const std::string& value = (*it)[1] == "content" ? o->content
                               : (*it)[1] == "color" ? o->color
                                                     : o->shape;
    EXPECT_EQ(value, (*it)[3].str()) << o->name << " " << (*it)[1];
  }
  const std::regex in_room(R"(\(= \(in-room ([a-z0-9-]+)\) ([a-z0-9-]+)\))");
  for (auto it = std::sregex_iterator(pddl.begin(), pddl.end(), in_room);
       it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1], room = (*it)[2];
    const Eigen::Vector2d where =
        name == w.robot.name    ? Eigen::Vector2d(w.robot.pose.head<2>())
        : w.findPerson(name)    ? Eigen::Vector2d(w.findPerson(name)->pose.head<2>())
        : w.findFurniture(name) ? Eigen::Vector2d(w.findFurniture(name)->pose.head<2>())
                                : Eigen::Vector2d(-1, -1);
    const mw::Room* r = w.roomAt(where);
    ASSERT_NE(r, nullptr) << name;
    EXPECT_EQ(r->name, room) << name << " at " << where.transpose();
  }
  // (connected a b) both ways <-> a door between a and b
  std::set<std::pair<std::string, std::string>> doors;
  for (const auto& [a, b] : w.connectedRooms()) {
    doors.insert({a, b});
    doors.insert({b, a});
  }
  const std::regex connected(R"(\(connected ([a-z-]+) ([a-z-]+)\))");
  std::set<std::pair<std::string, std::string>> kb;
  for (auto it = std::sregex_iterator(pddl.begin(), pddl.end(), connected);
       it != std::sregex_iterator(); ++it)
    kb.insert({(*it)[1], (*it)[2]});
  EXPECT_EQ(doors, kb);
  // vessels with a content are filled, the others empty
  for (const mw::Object& o : w.objects) EXPECT_EQ(o.fill > 0, !o.content.empty()) << o.name;
}

TEST(WorldFile, LabHasTwoShelvesATableAndTheUsersSeat) {
  const mw::WorldDescription w = mw::loadWorld(repo("worlds/lab.yaml"), MOBIMO_SOURCE_DIR);
  int shelves = 0, tables = 0, seats = 0;
  for (const auto& f : w.furniture) {
    shelves += f.type == "shelf";
    tables += f.type == "table";
    seats += f.type == "seat";
  }
  EXPECT_EQ(shelves, 2);
  EXPECT_EQ(tables, 1);
  EXPECT_EQ(seats, 1);
  ASSERT_EQ(w.persons.size(), 1u);
  EXPECT_TRUE(w.persons[0].seated);
}

TEST(WorldFile, ShelfBoardsBecomeSurfacesAndParts) {
  const mw::WorldDescription w = mw::loadWorld(repo("worlds/apartment.yaml"), MOBIMO_SOURCE_DIR);
  const mw::Furniture* shelf = w.findFurniture("shelf-right");
  ASSERT_NE(shelf, nullptr);
  EXPECT_EQ(shelf->surfaces.size(), 3u);
  EXPECT_EQ(shelf->parts.size(), 4u + 3u);  // two sides, back, top, three boards
  const mw::Object* b2 = w.findObject("b2");
  EXPECT_EQ(b2->surface, "board2");
  EXPECT_NEAR(b2->position.z(), 0.8 + 0.15, 1e-12);
  // the rose stands in its vase
  const mw::Object* r1 = w.findObject("r1");
  const mw::Object* v2 = w.findObject("v2");
  EXPECT_NEAR((r1->position - v2->position).head<2>().norm(), 0.0, 1e-12);
}

TEST(WorldFile, ErrorsNameTheLine) {
  std::string bad = kMinimal;
  bad.replace(bad.find("pose: [2, 2, 0]"), 15, "pose: [2, 2, 0], legs: 4");
  EXPECT_NE(errorOf(bad).find("w.yaml:6: unknown key 'legs'"), std::string::npos) << errorOf(bad);

  bad = kMinimal;
  bad.replace(bad.find("xy: [2.2, 2.1]"), 14, "xy: [3.0, 2.1]");
  EXPECT_NE(errorOf(bad).find("w.yaml:9:"), std::string::npos) << errorOf(bad);
  EXPECT_NE(errorOf(bad).find("not on a support surface of table"), std::string::npos);

  bad = kMinimal;
  bad.replace(bad.find("on: table"), 9, "on: sofa");
  EXPECT_NE(errorOf(bad).find("unknown holder 'sofa'"), std::string::npos) << errorOf(bad);

  bad = kMinimal;
  bad.replace(bad.find("room: room, pose: [2"), 10, "room: attic");
  EXPECT_NE(errorOf(bad).find("w.yaml:6: furniture table: unknown room 'attic'"), std::string::npos)
      << errorOf(bad);

  bad = kMinimal;
  bad.replace(bad.find("name: c1"), 8, "name: table");
  EXPECT_NE(errorOf(bad).find("duplicate name 'table'"), std::string::npos) << errorOf(bad);

  bad = kMinimal;
  bad.replace(bad.find("size: [1.0"), 10, "size: [-1.0");
  EXPECT_NE(errorOf(bad).find("size must be positive"), std::string::npos) << errorOf(bad);

  EXPECT_NE(errorOf("name: [unclosed").find("w.yaml:"), std::string::npos);
  EXPECT_THROW(mw::loadWorld("/nonexistent/world.yaml"), mw::WorldError);
}

TEST(WorldState, AttachAndDetachKeepTheStateConsistent) {
  auto w = std::make_shared<const mw::WorldDescription>(
      mw::parseWorld(kMinimal, "w.yaml", ".", MOBIMO_SOURCE_DIR));
  mw::WorldState s(w);
  EXPECT_EQ(s.base_pose, Eigen::Vector3d(1, 1, 0));
  EXPECT_EQ(s.arm.size(), 7);
  s.attach("c1");
  EXPECT_EQ(s.object("c1").on, "omnirob");
  EXPECT_THROW(s.attach("c1"), std::invalid_argument);
  s.detach({2.0, 2.0, 0.75}, 0.0, "table", "top");
  EXPECT_FALSE(s.attached());
  EXPECT_EQ(s.object("c1").on, "table");
  EXPECT_THROW(s.detach({0, 0, 0}, 0, "table"), std::invalid_argument);
  EXPECT_THROW(s.object("nothing"), std::invalid_argument);
  // the description did not change
  EXPECT_EQ(w->objects[0].on, "table");
  EXPECT_NEAR(w->objects[0].position.x(), 2.2, 1e-12);
}
