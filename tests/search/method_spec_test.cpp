// Method searches in the spec: "space", "method" and the seed range; their errors, their
// canonical JSON and why a stored method search can never be changed on resume.

#include <gtest/gtest.h>

#include <string>

#include "search/spec.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

json method_json() {
  return json::parse(R"({"name": "six",
    "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
    "space": [{"field": "controller.vl0", "min": -1, "max": 1},
              {"field": "controller.vr0", "min": -1, "max": 1},
              {"field": "controller.vl2", "min": -0.5, "max": 1}],
    "method": {"name": "cmaes", "budget": 500},
    "seeds": {"first": 1000001, "count": 999999}})");
}

std::string refusal(const json& j) {
  try {
    parse_spec(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(MethodSpec, ParsesSpaceMethodAndSeedRange) {
  const Spec s = parse_spec(method_json());
  EXPECT_EQ(s.grid(), nullptr);
  ASSERT_NE(s.method_search(), nullptr);
  const MethodSearch& m = *s.method_search();
  ASSERT_EQ(m.space.size(), 3u);
  EXPECT_EQ(m.space[2].axis.field, "controller.vl2");
  EXPECT_EQ(m.space[2].axis.column, "vl2");
  EXPECT_EQ(m.space[2].min, -0.5);
  EXPECT_EQ(m.space[2].max, 1.0);
  EXPECT_EQ(m.seed_first, 1000001u);
  EXPECT_EQ(m.seed_count, 999999u);
  EXPECT_EQ(s.cells(), 0);
  EXPECT_EQ(s.jobs(), 0);
  EXPECT_TRUE(enumerate_jobs(s).empty());
  ASSERT_EQ(s.fields().size(), 3u);
  EXPECT_EQ(s.fields()[0]->column, "vl0");
  const strategy::Box box = search_box(m);
  EXPECT_EQ(box.lo, (std::vector<double>{-1, -1, -0.5}));
  EXPECT_EQ(box.decimals, kSpaceDecimals);
  // A count N means seeds 1..N, as for a grid.
  json j = method_json();
  j["seeds"] = 800;
  const Spec counted = parse_spec(j);
  EXPECT_EQ(counted.method_search()->seed_first, 1u);
  EXPECT_EQ(counted.method_search()->seed_count, 800u);
}

TEST(MethodSpec, CanonicalJsonParsesBackToTheSameSpec) {
  const Spec s = parse_spec(method_json());
  const json canonical = spec_to_json(s);
  EXPECT_FALSE(canonical.contains("axes"));
  EXPECT_EQ(canonical["seeds"], (json{{"first", 1000001}, {"count", 999999}}));
  EXPECT_EQ(canonical["space"][0],
            (json{{"field", "controller.vl0"}, {"min", -1.0}, {"max", 1.0}, {"column", "vl0"}}));
  EXPECT_EQ(spec_to_json(parse_spec(canonical)), canonical);
  EXPECT_EQ(spec_change_error(s, parse_spec(canonical)), "");
}

TEST(MethodSpec, EveryMistakeGetsOneSentence) {
  json j = method_json();
  j.erase("space");
  EXPECT_EQ(refusal(j), "spec key method needs a space (the fields it searches).");
  j = method_json();
  j.erase("method");
  EXPECT_EQ(refusal(j), "spec key space needs a method (e.g. {\"name\": \"cmaes\", ...}).");
  j = method_json();
  j["axes"] = json::array({{{"field", "controller.vr2"}, {"values", {0.5}}}});
  EXPECT_EQ(refusal(j),
            "spec key axes cannot be combined with a method: a method search proposes its own "
            "jobs.");
  j = method_json();
  j["space"][1] = {{"field", "groups"}, {"min", 1}, {"max", 5}};
  EXPECT_EQ(refusal(j),
            "spec key space[1].field groups is not a real-valued field; a method searches real "
            "fields only.");
  j = method_json();
  j["space"][1]["min"] = 1;
  EXPECT_EQ(refusal(j), "spec key space[1] needs finite min < max.");
  j = method_json();
  j["space"][1]["max"] = 1.5;
  EXPECT_NE(refusal(j).find("spec key space[1] bound 1.5 is invalid"), std::string::npos)
      << refusal(j);
  j = method_json();  // each bound is valid alone, but 10 cm bollards do not fit a 60 cm arena
  j["scenario"]["bollards"] = true;
  j["space"][1] = {{"field", "arena"}, {"min", 60}, {"max", 450}};
  j["space"][2] = {{"field", "bollard_radius"}, {"min", 3}, {"max", 10}};
  EXPECT_EQ(refusal(j).rfind("spec key space has an invalid corner where arena=60, "
                             "bollard_radius=10: bollard_circle must be a fraction",
                             0),
            0u)
      << refusal(j);
  j["space"][2]["max"] = 6;  // 0.4 · 60 + 6 = 60 / 2: every corner fits
  EXPECT_EQ(refusal(j), "accepted");
  j = method_json();
  j["space"][2]["field"] = "controller.vl0";
  EXPECT_EQ(refusal(j), "spec key space[2].field lists controller.vl0 a second time.");
  j = method_json();
  j["method"]["lambda"] = 1;
  EXPECT_EQ(refusal(j), "spec method key lambda must be between 2 and 10000.");
  j = method_json();
  j["method"]["name"] = "annealing";
  EXPECT_EQ(refusal(j),
            "spec method key name must be one of cmaes, race, random (got \"annealing\").");
  j = method_json();
  j["seeds"] = {{"first", 1}, {"count", 100}};
  EXPECT_EQ(refusal(j),
            "the seed range holds 100 seeds, fewer than the budget of 500 simulations.");
  j = method_json();
  j["seeds"] = json::array({1, 2, 3});
  EXPECT_NE(refusal(j).find("spec key seeds of a method search must be a range"),
            std::string::npos);
}

TEST(MethodSpec, ANewMethodSeedOrSpaceIsAChangeNeverAnExtension) {
  const Spec stored = parse_spec(method_json());
  json j = method_json();
  j["method"]["seed"] = 2;
  const Spec reseeded = parse_spec(j);
  EXPECT_NE(spec_change_error(stored, reseeded).find("spec key method differs"), std::string::npos);
  EXPECT_FALSE(spec_extends(stored, reseeded));
  j = method_json();
  j["seeds"]["count"] = 1000000;
  EXPECT_NE(spec_change_error(stored, parse_spec(j)).find("spec key seeds differs"),
            std::string::npos);
  j = method_json();
  j["space"][2]["min"] = -1;
  EXPECT_NE(spec_change_error(stored, parse_spec(j)).find("spec key space differs"),
            std::string::npos);
  const Spec grid = load_preset("test-tiny");
  EXPECT_EQ(spec_change_error(grid, stored),
            "the search name differs (stored \"" + grid.name + "\", given \"six\").");
  json as_grid = spec_to_json(grid);
  as_grid["name"] = "six";
  EXPECT_EQ(spec_change_error(parse_spec(as_grid), stored),
            "the stored search is a grid and the given spec a method search.");
}

}  // namespace
}  // namespace swarmgrid
