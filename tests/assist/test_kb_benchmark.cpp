// assist::benchmarkKnowledgeBase() (behind `mobimo kb bench`) with a few writes: both
// synchronous settings run, a subscriber never has a change before the write that made it
// returned, the goal menu's update is part of its write, and bad options are errors.
#include <mobimo/assist/kb_benchmark.hpp>

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace assist = mobimo::assist;

TEST(KbBenchmark, WritesReachTheSubscriberAfterTheyReturn) {
  const assist::Domain domain =
      assist::loadDomain(std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/domestic.pddl");
  assist::KbBenchmarkOptions options;
  options.writes = 5;
  options.menu_objects = {20};
  const assist::KbBenchmark b = assist::benchmarkKnowledgeBase(domain, options);
  EXPECT_EQ(b.domain, domain.name);
  ASSERT_EQ(b.runs.size(), 2u);
  EXPECT_TRUE(b.runs[0].synchronous_full);
  EXPECT_FALSE(b.runs[1].synchronous_full);
  for (const assist::KbWriteRun& r : b.runs) {
    EXPECT_EQ(r.writes, 5);
    EXPECT_GT(r.writes_per_s, 0.0);
    EXPECT_LE(r.write.median_ms, r.write.max_ms);
    EXPECT_LE(r.write.median_ms, r.write_to_subscriber.median_ms);  // causality
    EXPECT_LE(r.write.max_ms, r.write_to_subscriber.max_ms);
  }
  ASSERT_EQ(b.menu.size(), 1u);
  EXPECT_EQ(b.menu[0].objects, 20);
  EXPECT_LE(b.menu[0].menu_update.max_ms, b.menu[0].write_with_menu.max_ms);
  const nlohmann::json json = assist::toJson(b);
  EXPECT_EQ(json["runs"][0]["synchronous"], "full");
  EXPECT_TRUE(json["menu"][0].contains("write_without_menu"));
  options.writes = 0;
  EXPECT_THROW(assist::benchmarkKnowledgeBase(domain, options), std::invalid_argument);
}
