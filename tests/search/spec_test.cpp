#include "search/spec.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "search/scenario_json.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

// The message of the std::invalid_argument that parse_spec throws ("" when it accepts).
std::string error_of(const json& j) {
  try {
    (void)parse_spec(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

json tiny() {
  return json::parse(R"({"name": "t", "scenario": {"groups": 2, "robots_per_group": 3,
    "arena": 80.0, "duration": 10.0},
    "axes": [{"field": "controller.vl2", "values": [-0.5, 0.5]},
             {"field": "controller.vr2", "from": -1, "to": 1, "step": 1}],
    "seeds": 2})");
}

TEST(Spec, ParsesAxesSeedsAndColumns) {
  const Spec s = parse_spec(tiny());
  ASSERT_NE(s.grid(), nullptr);
  EXPECT_EQ(s.method_search(), nullptr);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.base.groups, 2);
  ASSERT_EQ(s.grid()->axes.size(), 2u);
  EXPECT_EQ(s.grid()->axes[0].fields[0].column, "vl2");
  EXPECT_EQ(s.grid()->axes[1].fields[0].column, "vr2");
  EXPECT_EQ(s.grid()->axes[1].fields[0].kind, FieldKind::real);
  ASSERT_EQ(s.grid()->axes[1].size(), 3u);
  EXPECT_EQ(s.grid()->axes[1].fields[0].values[0].str(), "-1");
  EXPECT_EQ(s.grid()->axes[1].fields[0].values[1].str(), "0");
  EXPECT_EQ(s.grid()->seeds, (std::vector<uint64_t>{1, 2}));
  EXPECT_EQ(s.cells(), 6);
  EXPECT_EQ(s.jobs(), 12);
  EXPECT_EQ(s.find_field("controller.vr2"), s.find_field("vr2"));
}

TEST(Spec, ExplicitSeedListAndSeries) {
  json j = tiny();
  j["seeds"] = {7, 3, 11};
  j["series_every"] = 2.5;
  const Spec s = parse_spec(j);
  EXPECT_EQ(s.grid()->seeds, (std::vector<uint64_t>{7, 3, 11}));
  EXPECT_EQ(s.series_every, 2.5);
  EXPECT_EQ(spec_to_json(s)["seeds"], json({7, 3, 11}));
}

TEST(Spec, EveryInvalidFieldIsNamed) {
  struct Case {
    const char* patch;  // a JSON merge patch on tiny()
    const char* expected;
  };
  const Case cases[] = {
      {R"({"name": null})", "spec key name"},
      {R"({"name": "has space"})", "spec key name"},
      {R"({"name": 3})", "spec key name must be a string"},
      {R"({"seeds": null})", "spec key seeds is missing"},
      {R"({"seeds": 0})", "spec key seeds must be a count"},
      {R"({"seeds": -3})", "spec key seeds must be a count"},
      {R"({"seeds": []})", "spec key seeds must not be an empty list"},
      {R"({"seeds": [1, 1]})", "spec key seeds lists seed 1 twice"},
      {R"({"seeds": [1, -2]})", "spec key seeds[1]"},
      {R"({"seeds": "many"})", "spec key seeds must be a count or a list"},
      {R"({"scenario": {"arena": -5}})", "spec key scenario is invalid"},
      {R"({"scenario": {"colour": 1}})", "colour"},
      {R"({"scenario": 4})", "spec key scenario must be an object"},
      {R"({"axes": {}})", "spec key axes must be a list"},
      {R"({"axes": [3]})", "spec key axes[0] must be an object"},
      {R"({"axes": [{"values": [1]}]})", "spec key axes[0].field is missing"},
      {R"({"axes": [{"field": "controller.vl9", "values": [1]}]})",
       "spec key axes[0].field names no scenario key \"controller.vl9\""},
      {R"({"axes": [{"field": "controller", "values": [1]}]})", "spec key axes[0].field"},
      {R"({"axes": [{"field": 5, "values": [1]}]})", "spec key axes[0].field must be a string"},
      {R"({"axes": [{"field": "groups"}]})", "spec key axes[0] must give either values or"},
      {R"({"axes": [{"field": "groups", "values": [2], "from": 1}]})",
       "spec key axes[0] must give either values or"},
      {R"({"axes": [{"field": "groups", "values": []}]})",
       "spec key axes[0].values must be a non-empty list"},
      {R"({"axes": [{"field": "groups", "values": [2, 2.5]}]})",
       "spec key axes[0].values[1] must be a whole number"},
      {R"({"axes": [{"field": "groups", "values": [2, 0]}]})",
       "spec key axes[0] value 0 is invalid"},
      {R"({"axes": [{"field": "groups", "values": [2, 2]}]})",
       "spec key axes[0] lists value 2 twice"},
      {R"({"axes": [{"field": "bollards", "values": [1]}]})",
       "spec key axes[0].values[0] must be true or false"},
      {R"({"axes": [{"field": "bollards", "from": 0, "to": 1, "step": 1}]})",
       "spec key axes[0] sweeps boolean field bollards"},
      {R"({"axes": [{"field": "arena", "values": ["wide"]}]})", "spec key axes[0].values[0]"},
      {R"({"axes": [{"field": "arena", "values": [true]}]})",
       "spec key axes[0].values[0] must be a number"},
      {R"({"axes": [{"field": "arena", "from": 100, "to": 200}]})",
       "spec key axes[0].step is missing"},
      {R"({"axes": [{"field": "arena", "from": 100, "to": 200, "step": 0}]})",
       "spec key axes[0].step must not be zero"},
      {R"({"axes": [{"field": "arena", "from": 200, "to": 100, "step": 10}]})",
       "spec key axes[0].step must go from 200 towards 100"},
      {R"({"axes": [{"field": "arena", "from": 100, "to": 200, "step": 10, "size": 3}]})",
       "spec key axes[0].size is not allowed"},
      {R"({"axes": [{"field": "arena", "values": [100]}, {"field": "arena", "values": [200]}]})",
       "spec key axes[1].field sweeps arena a second time"},
      {R"({"axes": [{"zip": [{"field": "arena", "values": [100]}]}]})",
       "spec key axes[0].zip must be a list of at least two axes"},
      {R"({"axes": [{"zip": [{"field": "arena", "values": [100, 120]},
                             {"field": "robots_per_group", "values": [3]}]}]})",
       "spec key axes[0].zip[1] has 1 value but axes[0].zip[0] has 2 values"},
      {R"({"axes": [{"zip": [{"field": "arena", "values": [100, 100]},
                             {"field": "robots_per_group", "values": [3, 3]}]}]})",
       "spec key axes[0].zip lists (100, 3) twice"},
      {R"({"axes": [{"field": "arena", "values": [100], "column": "seed"}]})",
       "spec key axes[0].column \"seed\""},
      // Each value valid alone, the combination not: bollards do not fit a 14 cm arena.
      {R"({"axes": [{"field": "arena", "values": [200, 14]},
                    {"field": "bollards", "values": [false, true]}]})",
       "spec axes combine into an invalid scenario where arena=14, bollards=true: "
       "bollard_radius must be positive and at most a quarter of the arena side"},
      {R"({"axes": [{"zip": [{"field": "arena", "values": [200, 14]},
                             {"field": "bollards", "values": [true, true]}]}]})",
       "spec axes combine into an invalid scenario where arena=14, bollards=true"},
      {R"({"series_every": -1})", "spec key series_every"},
      {R"({"series_every": 0.05})", "spec key series_every"},
      {R"({"series_every": "often"})", "spec key series_every must be a number"},
      {R"({"jobs": 13})", "spec key jobs says 13 but the spec makes 12 jobs"},
      {R"({"cells": 7})", "spec key cells says 7 but the axes make 6 cells"},
      {R"({"colour": "red"})", "spec key colour is not allowed"},
  };
  for (const Case& c : cases) {
    json j = tiny();
    j.merge_patch(json::parse(c.patch));
    const std::string error = error_of(j);
    EXPECT_NE(error.find(c.expected), std::string::npos)
        << "patch " << c.patch << " gave \"" << error << "\"";
  }
  EXPECT_NE(error_of(json::array()).find("a spec must be a JSON object"), std::string::npos);
}

TEST(Spec, OriginPrefixesTheSentence) {
  json j = tiny();
  j["seeds"] = 0;
  try {
    (void)parse_spec(j, "spec file x.json");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("spec file x.json: spec key seeds", 0), 0u) << e.what();
  }
}

TEST(Spec, AmbiguousColumnsFallBackToTheFullPath) {
  json j = tiny();
  j["axes"] = json::parse(R"([{"field": "controller.vl0", "values": [0.1]},
                              {"field": "controller.vl2", "values": [0.2]},
                              {"field": "groups", "values": [2, 3]}])");
  const Spec s = parse_spec(j);
  EXPECT_EQ(s.grid()->axes[0].fields[0].column, "vl0");
  EXPECT_EQ(s.grid()->axes[2].fields[0].column, "groups");
  EXPECT_EQ(s.grid()->axes[2].fields[0].kind, FieldKind::integer);
}

TEST(Spec, JobEnumerationOrderAndKeys) {
  const Spec s = parse_spec(tiny());
  const auto jobs = enumerate_jobs(s);
  ASSERT_EQ(jobs.size(), 12u);
  // Seeds innermost, then the last axis, first axis outermost.
  EXPECT_EQ(jobs[0].values[0].str(), "-0.5");
  EXPECT_EQ(jobs[0].values[1].str(), "-1");
  EXPECT_EQ(jobs[0].seed, 1u);
  EXPECT_EQ(jobs[1].seed, 2u);
  EXPECT_EQ(jobs[2].values[1].str(), "0");
  EXPECT_EQ(jobs[6].values[0].str(), "0.5");
  EXPECT_EQ(job_key(s, jobs[3]), "controller.vl2=-0.5;controller.vr2=0;seed=2");
  std::set<std::string> keys;
  for (const Job& job : jobs) {
    EXPECT_EQ(job_at(s, job.index).values, job.values);
    keys.insert(job_key(s, job));
  }
  EXPECT_EQ(keys.size(), jobs.size());
  EXPECT_THROW(job_at(s, 12), std::out_of_range);
  const sim::Scenario sc = job_scenario(s, jobs[11]);
  EXPECT_EQ(sc.controller.vl2, 0.5);
  EXPECT_EQ(sc.controller.vr2, 1.0);
  EXPECT_EQ(sc.groups, 2);
  EXPECT_EQ(job_scenario_json(s, jobs[11].values)["controller"]["vl2"], 0.5);
}

// A small arena is fine without bollards (the bollard fields are then never read), also swept
// beside other axes; only a combination with bollards on is refused (EveryInvalidFieldIsNamed).
TEST(Spec, SmallArenaWithoutBollardsIsAcceptedBesideOtherAxes) {
  const Spec s = parse_spec(nlohmann::json::parse(R"({
    "name": "small", "scenario": {"groups": 1, "robots_per_group": 1, "duration": 1.0},
    "axes": [{"field": "arena", "values": [200, 14]},
             {"field": "bollards", "values": [false]},
             {"field": "bollard_radius", "values": [3.7, 3.5]}],
    "seeds": 1})"));
  for (const Job& job : enumerate_jobs(s)) EXPECT_NO_THROW(job_scenario(s, job));
}

TEST(Spec, ZippedAxesAdvanceTogether) {
  const Spec s = load_preset("test-zip");
  ASSERT_EQ(s.grid()->axes.size(), 2u);
  EXPECT_TRUE(s.grid()->axes[0].zipped());
  EXPECT_EQ(s.cells(), 6);  // 3 zipped pairs × bollards off/on
  EXPECT_EQ(s.jobs(), 12);
  std::set<std::pair<int, double>> pairs;
  for (const Job& job : enumerate_jobs(s)) {
    const sim::Scenario sc = job_scenario(s, job);
    pairs.insert({sc.robots_per_group, sc.arena});
  }
  EXPECT_EQ(pairs, (std::set<std::pair<int, double>>{{3, 80.0}, {6, 110.0}, {9, 140.0}}));
}

TEST(Spec, PresetsHaveThePaperCounts) {
  const Spec grid = load_preset("paper-grid");
  EXPECT_EQ(grid.jobs(), 13230);
  EXPECT_EQ(grid.cells(), 441);
  EXPECT_EQ(grid.grid()->seeds.size(), 30u);
  ASSERT_EQ(grid.grid()->axes[0].fields[0].values.size(), 21u);
  EXPECT_EQ(grid.grid()->axes[0].fields[0].values[1].str(), "-0.9");
  EXPECT_EQ(grid.grid()->axes[0].fields[0].values[20].str(), "1");
  EXPECT_EQ(grid.base.controller.vl0, -0.7);
  EXPECT_EQ(grid.base.controller.vr0, -1.0);
  EXPECT_EQ(grid.base.controller.vl1, 1.0);
  EXPECT_EQ(grid.base.controller.vr1, -1.0);
  EXPECT_EQ(grid.base.robots(), 75);
  EXPECT_EQ(grid.base.arena, 450.0);
  EXPECT_EQ(grid.base.duration, 2400.0);

  const Spec validation = load_preset("paper-validation");
  EXPECT_EQ(validation.jobs(), 200);
  EXPECT_EQ(validation.series_every, 10.0);
  EXPECT_EQ(validation.base.controller, sim::Controller{});

  EXPECT_EQ(load_preset("test-tiny").jobs(), 8);
  for (const PresetInfo& p : presets()) {
    const Spec s = load_preset(p.name);
    EXPECT_FALSE(p.description.empty()) << p.name;
    // The canonical JSON parses back to the same spec (what spec show prints).
    const Spec back = parse_spec(spec_show_json(s));
    EXPECT_EQ(spec_to_json(back), spec_to_json(s)) << p.name;
    EXPECT_TRUE(spec_change_error(s, back).empty()) << p.name;
  }
  EXPECT_THROW(load_preset("paper-gird"), std::invalid_argument);
  EXPECT_THROW(load_spec("/nonexistent/spec.json"), std::invalid_argument);
}

TEST(Spec, CanonicalJsonPrintsExactDecimals) {
  const std::string dumped = spec_to_json(load_preset("paper-grid")).dump();
  EXPECT_NE(dumped.find("-0.9,"), std::string::npos);
  EXPECT_EQ(dumped.find("0000000"), std::string::npos) << dumped;
}

TEST(Spec, ChangesAndExtensions) {
  const Spec base = parse_spec(tiny());
  EXPECT_EQ(spec_change_error(base, base), "");
  EXPECT_FALSE(spec_extends(base, base));

  json more_seeds = tiny();
  more_seeds["seeds"] = 5;
  EXPECT_EQ(spec_change_error(base, parse_spec(more_seeds)), "");
  EXPECT_TRUE(spec_extends(base, parse_spec(more_seeds)));

  json more_values = tiny();
  more_values["axes"][0]["values"] = {-0.5, 0.0, 0.5};
  EXPECT_TRUE(spec_extends(base, parse_spec(more_values)));

  json fewer_seeds = tiny();
  fewer_seeds["seeds"] = 1;
  EXPECT_NE(spec_change_error(base, parse_spec(fewer_seeds)).find("drops seed 2"),
            std::string::npos);

  json dropped = tiny();
  dropped["axes"][0]["values"] = {-0.5, 0.25};
  EXPECT_NE(spec_change_error(base, parse_spec(dropped)).find("controller.vl2 drops value 0.5"),
            std::string::npos);

  json arena = tiny();
  arena["scenario"]["arena"] = 90.0;
  EXPECT_NE(spec_change_error(base, parse_spec(arena)).find("scenario key arena differs"),
            std::string::npos);

  json renamed = tiny();
  renamed["name"] = "u";
  EXPECT_NE(spec_change_error(base, parse_spec(renamed)).find("name differs"), std::string::npos);

  json swapped = tiny();
  std::swap(swapped["axes"][0], swapped["axes"][1]);
  EXPECT_NE(spec_change_error(base, parse_spec(swapped)).find("axis 1 sweeps controller.vl2"),
            std::string::npos);

  json series = tiny();
  series["series_every"] = 1;
  EXPECT_NE(spec_change_error(base, parse_spec(series)).find("series_every differs"),
            std::string::npos);

  // The base value of a swept field does not matter: every job overrides it.
  json swept_base = tiny();
  swept_base["scenario"]["controller"] = {{"vl2", 0.9}};
  EXPECT_EQ(spec_change_error(base, parse_spec(swept_base)), "");
}

}  // namespace
}  // namespace swarmgrid
