// Every user-facing error of the `swarmgrid` CLI, as a table: the
// arguments, the exact sentence it prints on stderr (its only output) and its exit code. The
// sentences are recorded as printed now; a change to one is a change to the user interface and
// must update this table. $DIR stands for the test's working directory.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "process.h"
#include "spawn.h"

namespace swarmgrid::test {
namespace {

struct Case {
  std::vector<std::string> args;
  int code;
  std::string sentence;  // the whole output, without its newline
};

const char* const kPresets =
    "paper-grid, paper-validation, demo, test-tiny, test-small, test-zip, test-series";

// Files the cases refer to, written into the working directory.
void write_inputs(const TempDir& dir) {
  write_file(dir / "zero-step.json", R"({"name": "bad", "axes": [{"field": "controller.vl2",
    "from": 1.0, "to": 0.0, "step": 0.0}], "seeds": 2})");
  write_file(dir / "broken.json", "{\"name\": \n");
  write_file(dir / "colour.json", R"({"name": "x", "seeds": 2, "colour": 1})");
  write_file(dir / "no-seeds.json", R"({"name": "x"})");
  write_file(dir / "bad-name.json", R"({"name": "no spaces", "seeds": 1})");
  write_file(dir / "two-axes.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "groups", "values": [2, 3]}, {"field": "groups", "values": [4]}]})");
  write_file(dir / "bad-value.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "controller.vl2", "values": [0.5, 1.5]}]})");
  write_file(dir / "groups-zero.json", R"({"groups": 0})");
  write_file(dir / "arena-text.json", R"({"groups": 3, "arena": "big"})");
  write_file(dir / "scenario-key.json", R"({"colour": "red"})");
  write_file(dir / "huge-scenario.json", R"({"groups": 3, "arena": 1e400})");
  write_file(dir / "twice-scenario.json", R"({"groups": 3, "groups": 4})");
  write_file(dir / "huge-spec.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "controller.vl2", "from": -1, "to": 1e400, "step": 0.5}]})");
  write_file(dir / "twice-spec.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "groups", "values": [2], "values": [3]}]})");
  write_file(dir / "long-value.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "controller.vl2", "values": [0.5, 0.12345678901234567890123]}]})");
  write_file(dir / "long-step.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "controller.vl2", "from": 0, "to": 1, "step": 0.12345678901234567890123}]})");
  write_file(dir / "empty-values.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "groups", "values": []}]})");
  write_file(dir / "zip-lengths.json", R"({"name": "x", "seeds": 1, "axes": [{"zip": [
    {"field": "groups", "values": [2, 3]}, {"field": "arena", "values": [100]}]}]})");
  write_file(dir / "small-with-bollards.json", R"({"name": "x", "seeds": 1, "axes": [
    {"field": "arena", "values": [200, 14]}, {"field": "bollards", "values": [false, true]}]})");
  std::filesystem::create_directory(dir / "adir");
  write_file(dir / "notes.txt", "not a database\n");
}

std::vector<Case> cases() {
  const std::string presets = kPresets;
  return {
      // The command line itself.
      {{},
       2,
       "swarmgrid: a command is required: simulate, presets, spec, status, query, heatmap, "
       "retry, run, coordinator, worker, keygen, render, report, serve (see 'swarmgrid "
       "--help')."},
      {{"bogus"},
       2,
       "swarmgrid: unknown command \"bogus\"; the commands are simulate, presets, spec, status, "
       "query, heatmap, retry, run, coordinator, worker, keygen, render, report, serve (see "
       "'swarmgrid --help')."},
      {{"--bogus"}, 2, "swarmgrid: unknown argument --bogus (see 'swarmgrid --help')."},
      {{"presets", "extra"},
       2,
       "swarmgrid: unknown argument extra (see 'swarmgrid presets --help')."},
      {{"query"}, 2, "swarmgrid: A subcommand is required (see 'swarmgrid query --help')."},
      {{"spec"}, 2, "swarmgrid: A subcommand is required (see 'swarmgrid spec --help')."},

      // simulate: flags and values.
      {{"simulate", "--groups"},
       2,
       "swarmgrid: --groups needs a value (see 'swarmgrid simulate --help')."},
      {{"simulate", "--groups", "x"},
       2,
       "swarmgrid: invalid value x for --groups (see 'swarmgrid simulate --help')."},
      {{"simulate", "--groups", "0"},
       2,
       "swarmgrid: groups must be a whole number from 1 to 100, not 0."},
      {{"simulate", "--robots-per-group", "0"},
       2,
       "swarmgrid: robots_per_group must be a whole number from 1 to 100000, not 0."},
      {{"simulate", "--arena", "-5"},
       2,
       "swarmgrid: arena must be a side in cm larger than one robot diameter (7.4) and at most "
       "1e6, not -5."},
      {{"simulate", "--duration", "1.23"},
       2,
       "swarmgrid: duration must be a whole number of 0.1 s control periods, not 1.23."},
      {{"simulate", "--controller", "1,2"},
       2,
       "swarmgrid: --controller needs six comma-separated numbers vl0,vr0,vl1,vr1,vl2,vr2, not "
       "\"1,2\"."},
      {{"simulate", "--controller", "1,1,1,1,1,2"},
       2,
       "swarmgrid: controller.vr2 must be in [-1, 1], not 2."},
      {{"simulate", "--seed", "-1"},
       2,
       "swarmgrid: --seed must be a whole number from 0 to 18446744073709551615, not \"-1\"."},
      {{"simulate", "--motor-noise", "2"}, 2, "swarmgrid: motor_noise must be in [0, 1), not 2."},
      {{"simulate", "--footprint", "-1"},
       2,
       "swarmgrid: footprint must be from 0 (an ideal ray) to 10 pixel pitches, not -1."},
      {{"simulate", "--series", "out.csv"},
       2,
       "swarmgrid: --series and --every go together: give both, e.g. --series out.csv --every "
       "10."},
      {{"simulate", "--every", "-1", "--series", "out.csv"},
       2,
       "swarmgrid: --every must be a positive number of simulated seconds."},
      {{"simulate", "--duration", "1", "--every", "0.5", "--series", "adir"},
       2,
       "swarmgrid: cannot write adir: Is a directory."},

      // simulate: scenario files.
      {{"simulate", "--scenario", "missing.json"},
       2,
       "swarmgrid: cannot read scenario file missing.json: No such file or directory."},
      {{"simulate", "--scenario", "broken.json"},
       2,
       "swarmgrid: scenario file broken.json is not valid JSON (parse error at line 2, column 1: "
       "syntax error while parsing value - unexpected end of input; expected '[', '{', or a "
       "literal)."},
      {{"simulate", "--scenario", "groups-zero.json"},
       2,
       "swarmgrid: scenario file groups-zero.json: groups must be a whole number from 1 to 100, "
       "not 0."},
      {{"simulate", "--scenario", "arena-text.json"},
       2,
       "swarmgrid: scenario file arena-text.json: scenario key \"arena\" must be a number, not a "
       "string."},
      {{"simulate", "--scenario", "scenario-key.json"},
       2,
       "swarmgrid: scenario file scenario-key.json: unknown scenario key \"colour\"; the keys are "
       "groups, robots_per_group, arena, duration, bollards, bollard_radius, bollard_circle, "
       "motor_noise, footprint, controller."},

      // JSON itself: a number beyond a double, a key given twice, a decimal a double rounds.
      {{"simulate", "--scenario", "huge-scenario.json"},
       2,
       "swarmgrid: scenario file huge-scenario.json: scenario key \"arena\" is 1e400, which is "
       "beyond the range of a number (about ±1.8e308)."},
      {{"simulate", "--scenario", "twice-scenario.json"},
       2,
       "swarmgrid: scenario file twice-scenario.json: scenario key \"groups\" is given twice; "
       "give each key once."},
      {{"spec", "show", "huge-spec.json"},
       2,
       "swarmgrid: spec file huge-spec.json: spec key axes[0].to is 1e400, which is beyond the "
       "range of a number (about ±1.8e308)."},
      {{"run", "--spec", "huge-spec.json", "--db", "x.db"},
       2,
       "swarmgrid: spec file huge-spec.json: spec key axes[0].to is 1e400, which is beyond the "
       "range of a number (about ±1.8e308)."},
      {{"spec", "show", "twice-spec.json"},
       2,
       "swarmgrid: spec file twice-spec.json: spec key axes[0].values is given twice; give each "
       "key once."},
      {{"spec", "show", "long-value.json"},
       2,
       "swarmgrid: spec file long-value.json: spec key axes[0].values[1] is "
       "0.12345678901234567890123, which a number cannot hold digit for digit (it would be read "
       "as 0.12345678901234568); give at most 15 significant digits."},
      {{"spec", "show", "long-step.json"},
       2,
       "swarmgrid: spec file long-step.json: spec key axes[0].step is 0.12345678901234567890123, "
       "which a number cannot hold digit for digit (it would be read as 0.12345678901234568); "
       "give at most 15 significant digits."},
      {{"spec", "show", "empty-values.json"},
       2,
       "swarmgrid: spec file empty-values.json: spec key axes[0].values must be a non-empty "
       "list, not an empty list."},
      {{"spec", "show", "zip-lengths.json"},
       2,
       "swarmgrid: spec file zip-lengths.json: spec key axes[0].zip[1] has 1 value but "
       "axes[0].zip[0] has 2 values; zipped axes advance together and need the same number of "
       "values."},

      // Specs and presets.
      {{"spec", "show"}, 2, "swarmgrid: spec is required (see 'swarmgrid spec --help')."},
      {{"spec", "show", "no-such"},
       2,
       "swarmgrid: \"no-such\" is neither a preset (" + presets + ") nor a readable spec file."},
      {{"spec", "show", "missing.json"},
       2,
       "swarmgrid: \"missing.json\" is neither a preset (" + presets +
           ") nor a readable spec file."},
      {{"spec", "show", "zero-step.json"},
       2,
       "swarmgrid: spec file zero-step.json: spec key axes[0].step must not be zero."},
      {{"spec", "show", "broken.json"},
       2,
       "swarmgrid: spec file broken.json is not valid JSON (parse error at line 2, column 1: "
       "syntax error while parsing value - unexpected end of input; expected '[', '{', or a "
       "literal)."},
      {{"spec", "show", "colour.json"},
       2,
       "swarmgrid: spec file colour.json: spec key colour is not allowed (top-level keys: name, "
       "description, scenario, axes, seeds, series_every, cells, jobs, space, method)."},
      {{"spec", "show", "no-seeds.json"},
       2,
       "swarmgrid: spec file no-seeds.json: spec key seeds is missing (a count N for seeds 1..N, "
       "or a list)."},
      {{"spec", "show", "bad-name.json"},
       2,
       "swarmgrid: spec file bad-name.json: spec key name must be 1 to 100 letters, digits, '-', "
       "'_' or '.', not \"no spaces\"."},
      {{"spec", "show", "two-axes.json"},
       2,
       "swarmgrid: spec file two-axes.json: spec key axes[1].field sweeps groups a second time."},
      {{"spec", "show", "bad-value.json"},
       2,
       "swarmgrid: spec file bad-value.json: spec key axes[0] value 1.5 is invalid: controller.vl2 "
       "must be in [-1, 1], not 1.5."},
      {{"run", "--db", "x.db"}, 2, "swarmgrid: give exactly one of --preset NAME and --spec FILE."},
      {{"run", "--preset", "test-tiny", "--spec", "zero-step.json", "--db", "x.db"},
       2,
       "swarmgrid: give exactly one of --preset NAME and --spec FILE."},
      {{"run", "--preset", "nope", "--db", "x.db"},
       2,
       "swarmgrid: unknown preset \"nope\"; `swarmgrid presets` lists them."},
      {{"run", "--spec", "missing.json", "--db", "x.db"},
       2,
       "swarmgrid: cannot read spec file missing.json."},
      {{"run", "--spec", "zero-step.json", "--db", "x.db"},
       2,
       "swarmgrid: spec file zero-step.json: spec key axes[0].step must not be zero."},
      {{"run", "--spec", "small-with-bollards.json", "--db", "x.db"},
       2,
       "swarmgrid: spec file small-with-bollards.json: spec axes combine into an invalid "
       "scenario where arena=14, bollards=true: bollard_radius must be positive and at most a "
       "quarter of the arena side, not 3.7."},
      {{"coordinator", "--preset", "nope", "--db", "x.db", "--bind", "ipc://$DIR/c.sock"},
       2,
       "swarmgrid: unknown preset \"nope\"; `swarmgrid presets` lists them."},

      // run: flags and the database path.
      {{"run", "--preset", "test-tiny"},
       2,
       "swarmgrid: --db is required (see 'swarmgrid run --help')."},
      {{"run", "--preset", "test-tiny", "--db", "x.db", "--threads", "abc"},
       2,
       "swarmgrid: invalid value abc for --threads (see 'swarmgrid run --help')."},
      {{"run", "--preset", "test-tiny", "--db", "x.db", "--threads", "-1"},
       2,
       "swarmgrid: --threads must be from 0 (every core) to 4096."},
      {{"run", "--preset", "test-tiny", "--db", "x.db", "--progress", "loud"},
       2,
       "swarmgrid: --progress must be auto, bar, lines or none, not \"loud\"."},
      {{"run", "--preset", "test-tiny", "--db", "adir"},
       2,
       "swarmgrid: adir is a directory, not a database file."},
      {{"run", "--preset", "test-tiny", "--db", "no/such/dir/x.db"},
       2,
       "swarmgrid: cannot create database no/such/dir/x.db: directory $DIR/no/such/dir does not "
       "exist."},
      {{"run", "--preset", "test-tiny", "--db", "notes.txt"},
       2,
       "swarmgrid: notes.txt is not a swarmgrid database (it is not an SQLite file)."},

      // coordinator.
      {{"coordinator", "--preset", "test-tiny", "--db", "x.db", "--bind",
        "tcp://127.0.0.1:notaport"},
       2,
       "swarmgrid: the endpoint tcp://127.0.0.1:notaport has port notaport, which is not a TCP "
       "port (1 to 65535, or * for any free port)."},
      // libzmq itself accepts this port and listens.
      {{"coordinator", "--preset", "test-tiny", "--db", "x.db", "--bind", "tcp://127.0.0.1:99999"},
       2,
       "swarmgrid: the endpoint tcp://127.0.0.1:99999 has port 99999, which is not a TCP port (1 "
       "to 65535, or * for any free port)."},
      // Not a transport at all: said so before the encryption rule is applied.
      {{"coordinator", "--preset", "test-tiny", "--db", "x.db", "--bind", "nonsense://here"},
       2,
       "swarmgrid: \"nonsense://here\" is not an endpoint: use tcp://HOST:PORT or ipc://PATH."},
      // inproc:// reaches threads of one process: no worker could ever connect.
      {{"coordinator", "--preset", "test-tiny", "--db", "x.db", "--bind", "inproc://search"},
       2,
       "swarmgrid: a coordinator cannot serve inproc://search: inproc:// reaches only threads of "
       "the same process (`swarmgrid run` uses it); bind ipc://PATH or tcp://HOST:PORT."},
      {{"coordinator", "--preset", "test-tiny", "--db", "x.db", "--bind", "tcp://0.0.0.0:5555"},
       2,
       "swarmgrid: refusing to listen on tcp://0.0.0.0:5555 without encryption, since anyone who "
       "can reach it could join the search: create keys with `swarmgrid keygen --out DIR` and "
       "pass --curve-secret FILE.key_secret and --allow DIR (workers pass --curve-secret and "
       "--coordinator-key), or pass --insecure to accept the risk."},
      {{"coordinator", "--preset", "test-tiny", "--db", "x.db", "--bind", "ipc://$DIR/c.sock",
        "--progress", "loud"},
       2,
       "swarmgrid: --progress must be auto, bar, lines or none, not \"loud\"."},

      // worker.
      {{"worker"}, 2, "swarmgrid: --connect is required (see 'swarmgrid worker --help')."},
      {{"worker", "--connect", "tcp://127.0.0.1:1", "--patience", "soon"},
       2,
       "swarmgrid: --patience must be a duration such as 30s, 10m, 2h or 500ms, not \"soon\"."},
      {{"worker", "--connect", "tcp://127.0.0.1:1", "--threads", "-2"},
       2,
       "swarmgrid: --threads must be from 0 (every core) to 4096."},
      {{"worker", "--connect", "nonsense"},
       2,
       "swarmgrid: \"nonsense\" is not an endpoint: use tcp://HOST:PORT or ipc://PATH."},
      {{"worker", "--connect", "inproc://search"},
       2,
       "swarmgrid: a worker cannot connect to inproc://search: inproc:// reaches only threads of "
       "the same process; connect to the coordinator's ipc://PATH or tcp://HOST:PORT."},
      {{"worker", "--connect", "tcp://127.0.0.1:1", "--name", ""},
       2,
       "swarmgrid: --name must not be empty: it is the worker's identity in the results."},
      {{"worker", "--connect", "tcp://127.0.0.1:1", "--patience", "0"},
       2,
       "swarmgrid: --patience must be longer than 0, e.g. 500ms or 30s."},
      {{"worker", "--connect", "tcp://127.0.0.1:0"},
       2,
       "swarmgrid: the endpoint tcp://127.0.0.1:0 has port 0, which is not a TCP port (1 to "
       "65535)."},
      // An unreachable coordinator: retries said on stderr, then exit 3 after the patience.
      {{"worker", "--connect", "tcp://127.0.0.1:1", "--threads", "1", "--heartbeat-ms", "100",
        "--backoff-initial-ms", "100", "--patience", "1s"},
       3,
       "@unreachable"},

      // The readers and retry on a missing file, a directory, another file.
      {{"status"}, 2, "swarmgrid: --db is required (see 'swarmgrid status --help')."},
      {{"status", "--db", "missing.db"}, 2, "swarmgrid: missing.db does not exist."},
      {{"status", "--db", "adir"}, 2, "swarmgrid: adir is a directory, not a database file."},
      // serve: the bind rule, the token, the database.
      {{"serve", "--db", "notes.txt"},
       2,
       "swarmgrid: notes.txt is not a swarmgrid database (it is not an SQLite file)."},
      {{"serve", "--db", "notes.txt", "--bind", "0.0.0.0:8080"},
       2,
       "swarmgrid: refusing to serve 0.0.0.0:8080 without --token: a non-loopback address lets "
       "anyone who reaches it read the results (give --token SECRET, or --insecure to allow it "
       "anyway)."},
      {{"serve", "--db", "notes.txt", "--bind", "1.2.3.4"},
       2,
       "swarmgrid: --bind must be HOST:PORT (e.g. 127.0.0.1:8080, [::1]:8080, 0.0.0.0:8080), "
       "not \"1.2.3.4\"."},
      {{"serve", "--db", "notes.txt", "--token", "abc"},
       2,
       "swarmgrid: --token must be at least 16 characters without spaces (e.g. from 'openssl "
       "rand -hex 16')."},
      {{"status", "--db", "notes.txt"},
       2,
       "swarmgrid: notes.txt is not a swarmgrid database (it is not an SQLite file)."},
      {{"query", "cells", "--db", "missing.db"}, 2, "swarmgrid: missing.db does not exist."},
      {{"query", "jobs", "--db", "missing.db"}, 2, "swarmgrid: missing.db does not exist."},
      {{"query", "cells", "--db", "missing.db", "--format", "xml"},
       2,
       "swarmgrid: --format must be table, csv or json, not \"xml\"."},
      {{"retry", "--db", "missing.db"}, 2, "swarmgrid: missing.db does not exist."},
      {{"heatmap", "--db", "missing.db", "--out", "x.png"},
       2,
       "swarmgrid: missing.db does not exist."},
      {{"heatmap", "--db", "missing.db", "--fix", "vl2"},
       2,
       "swarmgrid: --fix must be AXIS=VALUE (e.g. --fix groups=3), not \"vl2\"."},
  };
}

std::string substituted(std::string text, const std::string& dir) {
  for (size_t at = text.find("$DIR"); at != std::string::npos; at = text.find("$DIR", at)) {
    text.replace(at, 4, dir);
    at += dir.size();
  }
  return text;
}

std::string shown(const std::vector<std::string>& args) {
  std::string out = "swarmgrid";
  for (const auto& a : args) out += " " + a;
  return out;
}

TEST(CliErrors, EveryErrorIsItsExactSentenceAndExitCode) {
  TempDir dir;
  write_inputs(dir);
  const std::string d = dir.path().string();
  int n = 0;
  for (const Case& c : cases()) {
    std::vector<std::string> args;
    for (const auto& a : c.args) args.push_back(substituted(a, d));
    Limits limits;
    limits.cwd = dir.path();
    limits.timeout_s = 60;
    const Outcome o = run_limited(args, dir / "out.log", limits);
    std::string text = o.output;
    if (!text.empty() && text.back() == '\n') text.pop_back();
    SCOPED_TRACE(shown(c.args));
    EXPECT_EQ(o.code, c.code) << o.output;
    if (c.sentence == "@unreachable") {
      // Several lines by design: one per retry, then the verdict.
      EXPECT_GE(count_of(text, "worker: no reply from the coordinator at tcp://127.0.0.1:1"), 1)
          << text;
      EXPECT_NE(text.find("worker: giving up: no coordinator at tcp://127.0.0.1:1 for "),
                std::string::npos)
          << text;
      EXPECT_EQ(text.find("swarmgrid: "), std::string::npos) << text;
      ++n;
      continue;
    }
    if (c.sentence.rfind('@', 0) == 0) {
      // Not recorded yet: print it for the table.
      std::cout << "  RECORD " << c.sentence << " exit " << o.code << ": " << text << std::endl;
      continue;
    }
    EXPECT_EQ(text, substituted(c.sentence, d));
    ++n;
  }
  std::cout << "  " << n << " user-facing errors checked" << std::endl;
  // Nothing a refused command was given became a database.
  EXPECT_FALSE(std::filesystem::exists(dir / "x.db"));
}

}  // namespace
}  // namespace swarmgrid::test
