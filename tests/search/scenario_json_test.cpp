#include "search/scenario_json.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace swarmgrid {
namespace {

using nlohmann::json;

// The message of the std::invalid_argument that parsing `text` on the defaults throws.
std::string error_of(const std::string& text) {
  try {
    scenario_from_json(json::parse(text));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScenarioJson, DefaultsArePapersScenario) {
  const json j = scenario_to_json(sim::Scenario{});
  EXPECT_EQ(j["groups"], 3);
  EXPECT_EQ(j["robots_per_group"], 25);
  EXPECT_EQ(j["arena"], 450.0);
  EXPECT_EQ(j["duration"], 2400.0);
  EXPECT_EQ(j["bollards"], false);
  EXPECT_EQ(j["controller"], json::parse(R"({"vl0":-0.7,"vr0":-1.0,"vl1":1.0,"vr1":-1.0,
                                             "vl2":-0.7,"vr2":-1.0})"));
}

TEST(ScenarioJson, EveryKeyIsWrittenInDocumentedOrder) {
  const nlohmann::ordered_json j = scenario_to_ordered_json(sim::Scenario{});
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, scenario_keys());
  std::vector<std::string> wheels;
  for (const auto& [k, v] : j["controller"].items()) wheels.push_back(k);
  EXPECT_EQ(wheels, controller_keys());
  EXPECT_EQ(json::parse(j.dump()), scenario_to_json(sim::Scenario{}));
}

TEST(ScenarioJson, RoundTripsExactly) {
  sim::Scenario s;
  s.groups = 5;
  s.robots_per_group = 30;
  s.arena = 123.456789012345678;
  s.duration = 1800;
  s.bollards = true;
  s.bollard_radius = 5.5;
  s.bollard_circle = 0.3;
  s.motor_noise = 0.1 + 0.2;  // 0.30000000000000004 must survive the text form
  s.footprint = 0;
  s.controller = {0.1, -0.2, 0.3, -0.4, 1.0 / 3.0, -1.0};
  const sim::Scenario back = scenario_from_json(json::parse(scenario_to_json(s).dump()));
  EXPECT_EQ(back, s);
}

TEST(ScenarioJson, MissingKeysKeepTheBase) {
  sim::Scenario base;
  base.groups = 4;
  base.controller.vr2 = 0.5;
  const sim::Scenario s = scenario_from_json(json::parse(R"({"arena": 200,
                                                             "controller": {"vl2": 1}})"),
                                             base);
  EXPECT_EQ(s.groups, 4);
  EXPECT_EQ(s.arena, 200.0);
  EXPECT_EQ(s.controller.vl2, 1.0);
  EXPECT_EQ(s.controller.vr2, 0.5);
  EXPECT_EQ(scenario_from_json(json::object()), sim::Scenario{});
}

TEST(ScenarioJson, WholeFloatIsACount) {
  EXPECT_EQ(scenario_from_json(json::parse(R"({"groups": 2.0})")).groups, 2);
}

TEST(ScenarioJson, UnknownKeyIsNamed) {
  EXPECT_NE(error_of(R"({"grups": 3})").find("\"grups\""), std::string::npos);
  EXPECT_NE(error_of(R"({"controller": {"vl3": 0}})").find("\"controller.vl3\""),
            std::string::npos);
}

TEST(ScenarioJson, WrongTypeIsNamed) {
  EXPECT_NE(error_of(R"({"arena": "450"})").find("\"arena\" must be a number"), std::string::npos);
  EXPECT_NE(error_of(R"({"groups": 2.5})").find("\"groups\" must be a whole number"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"bollards": 1})").find("\"bollards\" must be true or false"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"controller": [1, 2]})").find("\"controller\" must be an object"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"controller": {"vr1": null}})").find("\"controller.vr1\""),
            std::string::npos);
  EXPECT_NE(error_of(R"([1, 2])").find("must be a JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"robots_per_group": 1e12})").find("\"robots_per_group\" is out of range"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"groups": 99999999999})").find("\"groups\" is out of range"),
            std::string::npos);
}

TEST(ScenarioJson, OutOfRangeIsNamed) {
  EXPECT_NE(error_of(R"({"groups": 0})").find("groups"), std::string::npos);
  EXPECT_NE(error_of(R"({"robots_per_group": -3})").find("robots_per_group"), std::string::npos);
  EXPECT_NE(error_of(R"({"arena": -1})").find("arena"), std::string::npos);
  EXPECT_NE(error_of(R"({"duration": 0})").find("duration"), std::string::npos);
  EXPECT_NE(error_of(R"({"motor_noise": 2})").find("motor_noise"), std::string::npos);
  EXPECT_NE(error_of(R"({"controller": {"vl2": 1.5}})").find("controller.vl2"), std::string::npos);
}

// The bollards' fit is checked only when there are bollards: a 30 cm arena is a valid arena
// without them, and with them the sentence names the bollards' circle.
TEST(ScenarioJson, SmallArenaNeedsNoBollardRoom) {
  EXPECT_EQ(error_of(R"({"arena": 30})"), "(no error)");
  EXPECT_EQ(error_of(R"({"arena": 10, "bollards": false})"), "(no error)");
  EXPECT_NE(error_of(R"({"arena": 30, "bollards": true})").find("bollard_circle must be"),
            std::string::npos);
}

}  // namespace
}  // namespace swarmgrid
