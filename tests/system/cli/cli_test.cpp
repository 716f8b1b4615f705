// Runs the built `swarmgrid` binary as a real process and checks what a user sees.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "proto/messages.h"
#include "search/scenario_json.h"
#include "sim/version.h"

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using Outcome = test::Captured;

void spit(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "swarmgrid-cli-XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs swarmgrid with `args`, stdout and stderr captured through files in the temp dir.
  Outcome run(const std::vector<std::string>& args) { return test::run_captured(args, dir_); }

  json run_json(const std::vector<std::string>& args) {
    const Outcome o = run(args);
    EXPECT_EQ(o.exit_code, 0) << o.err;
    EXPECT_EQ(o.err, "");
    try {
      return json::parse(o.out);
    } catch (const json::parse_error& e) {
      ADD_FAILURE() << "stdout is not JSON: " << o.out;
      return json();
    }
  }

  // Bad input: one line on stderr, nothing on stdout, exit 2.
  void expect_refused(const std::vector<std::string>& args, const std::string& needle) {
    const Outcome o = run(args);
    std::string cmd;
    for (const auto& a : args) cmd += " " + a;
    EXPECT_EQ(o.exit_code, 2) << cmd;
    EXPECT_EQ(o.out, "") << cmd;
    ASSERT_FALSE(o.err.empty()) << cmd;
    EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << cmd << ": " << o.err;
    EXPECT_EQ(o.err.rfind("swarmgrid: ", 0), 0u) << cmd << ": " << o.err;
    EXPECT_NE(o.err.find(needle), std::string::npos) << cmd << ": " << o.err;
  }

  fs::path dir_;
};

TEST_F(Cli, SimulatePrintsOneObjectWithEveryKey) {
  const Outcome o = run({"simulate", "--duration", "60"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(o.out);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys,
            (std::vector<std::string>{"cost", "d", "u", "pc", "pc_groups", "u_groups", "d_groups",
                                      "steps", "sim_version", "seed", "scenario", "wall_seconds"}));
  EXPECT_EQ(j["steps"], 600);
  EXPECT_EQ(j["seed"], 1);
  EXPECT_EQ(j["sim_version"], sim::kSimVersion);
  EXPECT_EQ(j["pc_groups"].size(), 3u);
  EXPECT_EQ(j["u_groups"].size(), 3u);
  EXPECT_EQ(j["d_groups"].size(), 3u);
  EXPECT_GT(j["cost"].get<double>(), 0);
  EXPECT_GE(j["wall_seconds"].get<double>(), 0);
  sim::Scenario expected;
  expected.duration = 60;
  EXPECT_EQ(json::parse(j["scenario"].dump()), scenario_to_json(expected));
  // d is the sum of the group diameters.
  double d = 0;
  for (const auto& g : j["d_groups"]) d += g.get<double>();
  EXPECT_NEAR(j["d"].get<double>(), d, 1e-9 * d);
}

TEST_F(Cli, SameSeedSameOutput) {
  const std::vector<std::string> args = {"simulate", "--duration", "60", "--seed", "7"};
  json a = run_json(args), b = run_json(args);
  json c = run_json({"simulate", "--duration", "60", "--seed", "8"});
  a.erase("wall_seconds");
  b.erase("wall_seconds");
  c.erase("wall_seconds");
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_EQ(a["seed"], 7);
  EXPECT_NE(a["cost"], c["cost"]);  // the seed matters, so equality above means something
}

TEST_F(Cli, FlagsOverrideScenarioFile) {
  spit(dir_ / "s.json",
       R"({"groups": 2, "robots_per_group": 5, "arena": 100, "duration": 30, "bollards": true,
           "controller": {"vl2": 0.5}})");
  const json j = run_json({"simulate", "--scenario", (dir_ / "s.json").string(), "--groups", "4",
                           "--no-bollards", "--controller", "-1,1,0.5,-0.5,0.25,-0.25"});
  const json& s = j["scenario"];
  EXPECT_EQ(s["groups"], 4);            // flag
  EXPECT_EQ(s["robots_per_group"], 5);  // file
  EXPECT_EQ(s["arena"], 100.0);         // file
  EXPECT_EQ(s["bollards"], false);      // flag
  EXPECT_EQ(s["motor_noise"], 0.05);    // default
  EXPECT_EQ(s["controller"], json::parse(R"({"vl0":-1,"vr0":1,"vl1":0.5,"vr1":-0.5,
                                             "vl2":0.25,"vr2":-0.25})"));
  EXPECT_EQ(j["steps"], 300);
  EXPECT_EQ(j["pc_groups"].size(), 4u);
}

TEST_F(Cli, PrintScenarioRoundTripsThroughScenarioFile) {
  const Outcome defaults = run({"simulate", "--print-scenario"});
  ASSERT_EQ(defaults.exit_code, 0) << defaults.err;
  EXPECT_EQ(json::parse(defaults.out), scenario_to_json(sim::Scenario{}));

  const std::vector<std::string> flags = {"--groups",
                                          "2",
                                          "--robots-per-group",
                                          "6",
                                          "--arena",
                                          "80",
                                          "--duration",
                                          "20",
                                          "--bollards",
                                          "--footprint",
                                          "0",
                                          "--motor-noise",
                                          "0.1",
                                          "--controller",
                                          "0.1,0.2,0.3,-0.4,-0.5,-0.6"};
  std::vector<std::string> print = {"simulate", "--print-scenario"};
  print.insert(print.end(), flags.begin(), flags.end());
  const Outcome printed = run(print);
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  spit(dir_ / "printed.json", printed.out);
  const Outcome again =
      run({"simulate", "--print-scenario", "--scenario", (dir_ / "printed.json").string()});
  EXPECT_EQ(again.out, printed.out);

  // And the run from the file is the run from the flags.
  std::vector<std::string> by_flags = {"simulate"};
  by_flags.insert(by_flags.end(), flags.begin(), flags.end());
  json a = run_json(by_flags);
  json b = run_json({"simulate", "--scenario", (dir_ / "printed.json").string()});
  a.erase("wall_seconds");
  b.erase("wall_seconds");
  EXPECT_EQ(a.dump(), b.dump());
}

TEST_F(Cli, SeriesHasRowsEveryIntervalFromZero) {
  const fs::path csv = dir_ / "series.csv";
  const json j = run_json(
      {"simulate", "--duration", "60", "--groups", "2", "--series", csv.string(), "--every", "10"});
  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "t,d,u,pc,pc_g0,pc_g1");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) {
      char* end = nullptr;
      row.push_back(std::strtod(f.c_str(), &end));
      EXPECT_EQ(*end, '\0') << line;
    }
    EXPECT_EQ(row.size(), 6u) << line;
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 7u);
  for (std::size_t k = 0; k < rows.size(); ++k)
    EXPECT_EQ(rows[k][0], 10.0 * static_cast<double>(k));
  // The last row is the end of the run, printed exactly.
  EXPECT_EQ(rows.back()[1], j["d"].get<double>());
  EXPECT_EQ(rows.back()[2], j["u"].get<double>());
  EXPECT_EQ(rows.back()[3], j["pc"].get<double>());
  EXPECT_EQ(rows.back()[4], j["pc_groups"][0].get<double>());
  EXPECT_EQ(rows.back()[5], j["pc_groups"][1].get<double>());
  EXPECT_NE(rows.front()[1], rows.back()[1]);  // robots moved between t = 0 and t = 60
}

TEST_F(Cli, BadInputIsOneSentenceAndExitTwo) {
  expect_refused({"simulate", "--frobnicate"}, "--frobnicate");
  expect_refused({"simulate", "--controller", "-0.7,-1,1,-1,-0.7,1.5"}, "controller.vr2");
  expect_refused({"simulate", "--controller", "1,1,1,1,1"}, "six");
  expect_refused({"simulate", "--controller", "1,1,1,1,1,x"}, "six");
  expect_refused({"simulate", "--groups", "0"}, "groups");
  expect_refused({"simulate", "--robots-per-group", "-3"}, "robots_per_group");
  expect_refused({"simulate", "--arena", "-5"}, "arena");
  expect_refused({"simulate", "--groups", "three"}, "--groups");
  expect_refused({"simulate", "--seed", "-1"}, "--seed");
  expect_refused({"simulate", "--duration", "0.05"}, "duration");
  expect_refused({"simulate", "--groups", "3", "--robots-per-group", "2000", "--arena", "50",
                  "--duration", "1"},
                 "cannot place");
  expect_refused({"simulate", "--series", (dir_ / "x.csv").string()}, "--every");
  expect_refused({"simulate", "--every", "10"}, "--series");
  expect_refused(
      {"simulate", "--series", (dir_ / "x.csv").string(), "--every", "0.05", "--duration", "1"},
      "series");
  expect_refused({"simulate", "--duration", "1", "--series",
                  (dir_ / "no-such-dir" / "x.csv").string(), "--every", "1"},
                 "cannot write");
  expect_refused({"simulate", "--seed", "1.5"}, "--seed");
  expect_refused({"simulate", "--groups"}, "--groups");
  expect_refused({}, "a command is required");
  expect_refused({"--frobnicate"}, "unknown argument --frobnicate");
  expect_refused({"simulate", "--arena", "100", "--bollard-circle", "0.3"},
                 "unknown arguments --bollard-circle 0.3");
  expect_refused({"frobnicate"}, "unknown command \"frobnicate\"");

  spit(dir_ / "bad.json", "{\"groups\": 3,\n \"arena\": 450,,\n}");
  expect_refused({"simulate", "--scenario", (dir_ / "bad.json").string()}, "not valid JSON");
  spit(dir_ / "text.json", "groups = 3\n");
  expect_refused({"simulate", "--scenario", (dir_ / "text.json").string()}, "not valid JSON");
  spit(dir_ / "unknown.json", R"({"groups": 3, "grups": 4})");
  expect_refused({"simulate", "--scenario", (dir_ / "unknown.json").string()}, "\"grups\"");
  spit(dir_ / "type.json", R"({"arena": "big"})");
  expect_refused({"simulate", "--scenario", (dir_ / "type.json").string()}, "\"arena\"");
  spit(dir_ / "range.json", R"({"controller": {"vl1": -2}})");
  expect_refused({"simulate", "--scenario", (dir_ / "range.json").string()}, "controller.vl1");
  expect_refused({"simulate", "--scenario", (dir_ / "missing.json").string()}, "cannot read");
}

// The commands a new user reaches for first show how they are called; no CLI11 artefact is
// printed; every query prints the same format by default.
TEST_F(Cli, HelpShowsExamples) {
  for (const std::string command :
       {"simulate", "run", "coordinator", "worker", "heatmap", "query", "status"}) {
    const Outcome o = run({command, "--help"});
    EXPECT_EQ(o.exit_code, 0) << command;
    EXPECT_NE(o.out.find("Example"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("\n  swarmgrid " + command + " "), std::string::npos) << o.out;
  }
  const std::string simulate = run({"simulate", "--help"}).out;
  EXPECT_EQ(simulate.find('{'), std::string::npos) << simulate;
  EXPECT_NE(simulate.find("--no-bollards"), std::string::npos) << simulate;
  EXPECT_NE(run({"query", "jobs", "--help"}).out.find("table (default)"), std::string::npos);
  EXPECT_NE(run({"query", "cells", "--help"}).out.find("table (default)"), std::string::npos);
  // --bollards and --no-bollards still set and clear the flag, and do not go together.
  EXPECT_NE(run({"simulate", "--bollards", "--print-scenario"}).out.find("\"bollards\": true"),
            std::string::npos);
  EXPECT_NE(run({"simulate", "--no-bollards", "--print-scenario"}).out.find("\"bollards\": false"),
            std::string::npos);
  EXPECT_EQ(run({"simulate", "--bollards", "--no-bollards"}).exit_code, 2);
}

TEST_F(Cli, HelpAndVersionExitZero) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, std::vector<std::string>{"simulate", "--help"}}) {
    const Outcome o = run(args);
    EXPECT_EQ(o.exit_code, 0);
    EXPECT_NE(o.out.find("simulate"), std::string::npos) << o.out;
  }
  EXPECT_NE(run({"simulate", "--help"}).out.find("--controller"), std::string::npos);
  const Outcome v = run({"--version"});
  EXPECT_EQ(v.exit_code, 0) << v.err;
  EXPECT_EQ(v.out.rfind("swarmgrid ", 0), 0u) << v.out;
  EXPECT_NE(v.out.find("sim_version: " + std::to_string(sim::kSimVersion) + "\n"),
            std::string::npos)
      << v.out;
  EXPECT_NE(v.out.find("protocol_version: " + std::to_string(proto::kProtocolVersion) + "\n"),
            std::string::npos)
      << v.out;
  EXPECT_NE(v.out.find("compiler: "), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("-ffp-contract=off"), std::string::npos) << v.out;
}

}  // namespace
}  // namespace swarmgrid
