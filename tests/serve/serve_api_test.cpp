// `swarmgrid serve` as a real process on a loopback port: every endpoint of its JSON API against
// what `swarmgrid query` says of the same file, the bad requests (one sentence, 4xx), path
// traversal, the Host check, the token, the bind rule, and the database left byte for byte as
// it was.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "process.h"
#include "serve/serve.h"
#include "sql.h"

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers (which
// the project's headers may include).
#include <httplib.h>

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::Captured;
using test::Process;
using test::TempDir;
using namespace std::chrono_literals;

// 3 x 3 wheel speeds x 2 group counts x 2 seeds of a small, short scenario with a time series.
const char* kSpec = R"({
  "name": "serve-api-test",
  "description": "3 x 3 x 2 cells, 2 seeds",
  "scenario": {"groups": 2, "robots_per_group": 4, "arena": 100.0, "duration": 60.0},
  "axes": [{"field": "controller.vl2", "values": [-1.0, 0.0, 1.0]},
           {"field": "controller.vr2", "values": [-1.0, 0.0, 1.0]},
           {"field": "groups", "values": [2, 3]}],
  "seeds": 2,
  "series_every": 10.0
})";
constexpr int kJobs = 36;
const std::string kToken = "0123456789abcdef0123";

// A `swarmgrid serve` on a free loopback port, stopped (SIGTERM) at destruction.
class Server {
 public:
  Server(const std::vector<std::string>& args, const fs::path& log) : log_(log) {
    std::vector<std::string> all = {"serve", "--bind", "127.0.0.1:0"};
    all.insert(all.end(), args.begin(), args.end());
    process_ = Process(all, log);
    const bool up = test::eventually([&] {
      const std::string text = test::read_file(log_);
      const auto at = text.find("http://127.0.0.1:");
      if (at == std::string::npos) return false;
      port_ = std::stoi(text.substr(at + 17));
      return true;
    });
    if (!up) ADD_FAILURE() << "serve did not start: " << test::read_file(log_);
  }
  ~Server() {
    if (process_.running()) {
      process_.signal(SIGTERM);
      EXPECT_EQ(process_.wait(10s), 0) << test::read_file(log_);
    }
  }
  int port() const { return port_; }
  httplib::Result get(const std::string& path, const httplib::Headers& headers = {}) const {
    httplib::Client client("127.0.0.1", port_);
    client.set_connection_timeout(5);
    client.set_read_timeout(120);
    return client.Get(path.c_str(), headers);
  }
  json get_json(const std::string& path, int status = 200) const {
    auto r = get(path);
    if (!r) {
      ADD_FAILURE() << path << ": no response";
      return json();
    }
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << path;
    return json::parse(r->body, nullptr, false);
  }
  // The raw bytes a client sends: no URL normalisation on the way.
  std::string raw(const std::string& request_line) const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port_));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd);
      return "";
    }
    const std::string req = request_line + "\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    (void)::write(fd, req.data(), req.size());
    std::string out;
    char buf[4096];
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
    ::close(fd);
    return out;
  }

 private:
  fs::path log_;
  Process process_;
  int port_ = 0;
};

class ServeApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    db_ = dir_->file("search.db");
    test::write_file(*dir_ / "spec.json", kSpec);
    const Captured run = test::run_captured({"run", "--spec", dir_->file("spec.json"), "--db", db_,
                                             "--threads", "2", "--progress", "none"},
                                            dir_->path());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    // One job failed for good, as a worker's errors would leave it.
    test::SqlFile sql(db_, true);
    sql.exec(
        "DELETE FROM series WHERE job_id = 35; DELETE FROM results WHERE job_id = 35; UPDATE "
        "jobs SET state = 'failed', attempts = 3, error = 'the scenario cannot be placed' "
        "WHERE id = 35");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static json query(const std::string& what) {
    const Captured q =
        test::run_captured({"query", what, "--db", db_, "--format", "json"}, dir_->path());
    EXPECT_EQ(q.exit_code, 0) << q.err;
    return json::parse(q.out);
  }
  static Captured run(const std::vector<std::string>& args) {
    return test::run_captured(args, dir_->path(), 30s);
  }

  void SetUp() override {
    server_ = std::make_unique<Server>(std::vector<std::string>{"--db", db_}, *dir_ / "serve.log");
  }
  void TearDown() override { server_.reset(); }

  // A 4xx with a JSON body holding one sentence that contains `needle`.
  void expect_refused(const std::string& path, int status, const std::string& needle) {
    auto r = server_->get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    const json body = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(body.is_object() && body.contains("error")) << path << ": " << r->body;
    const std::string sentence = body["error"];
    EXPECT_NE(sentence.find(needle), std::string::npos) << path << ": " << sentence;
    EXPECT_EQ(sentence.back(), '.') << sentence;
    EXPECT_EQ(body["status"], status);
  }

  static TempDir* dir_;
  static std::string db_;
  std::unique_ptr<Server> server_;
};
TempDir* ServeApi::dir_ = nullptr;
std::string ServeApi::db_;

TEST_F(ServeApi, DbsListsTheDatabase) {
  const json dbs = server_->get_json("/api/dbs");
  ASSERT_EQ(dbs.size(), 1u);
  EXPECT_EQ(dbs[0]["id"], 0);
  EXPECT_EQ(dbs[0]["name"], "serve-api-test");
  EXPECT_EQ(dbs[0]["path"], db_);
}

TEST_F(ServeApi, OverviewHasCountsWorkersProvenanceAndFailures) {
  const json o = server_->get_json("/api/db/0/overview");
  EXPECT_EQ(o["name"], "serve-api-test");
  EXPECT_EQ(o["description"], "3 x 3 x 2 cells, 2 seeds");
  EXPECT_EQ(
      o["counts"],
      (json{{"total", kJobs}, {"done", kJobs - 1}, {"failed", 1}, {"leased", 0}, {"pending", 0}}));
  EXPECT_EQ(o["state"], "finished");
  EXPECT_TRUE(o["eta_seconds"].is_null());
  EXPECT_EQ(o["spec"]["name"], "serve-api-test");
  ASSERT_EQ(o["axes"].size(), 3u);
  EXPECT_EQ(o["axes"][2]["fields"][0]["column"], "groups");
  EXPECT_EQ(o["axes"][2]["fields"][0]["kind"], "integer");
  EXPECT_EQ(o["axes"][2]["fields"][0]["values"], (json{2, 3}));
  ASSERT_EQ(o["workers"].size(), 1u);
  EXPECT_EQ(o["workers"][0]["threads"], 2);
  EXPECT_EQ(o["workers"][0]["results"], kJobs - 1);  // the failed job's result was removed
  ASSERT_EQ(o["provenance"].size(), 1u);
  EXPECT_EQ(o["provenance"][0]["event"], "create");
  EXPECT_EQ(o["provenance"][0]["jobs_added"], kJobs);
  // `swarmgrid run` binds its in-process endpoint and records it.
  ASSERT_TRUE(o["provenance"][0]["endpoint"].is_string()) << o["provenance"][0];
  EXPECT_EQ(o["provenance"][0]["endpoint"].get<std::string>().rfind("inproc://swarmgrid-run-", 0),
            0u);
  EXPECT_EQ(o["failed"]["total"], 1);
  ASSERT_EQ(o["failed"]["jobs"].size(), 1u);
  EXPECT_EQ(o["failed"]["jobs"][0]["id"], 35);
  EXPECT_EQ(o["failed"]["jobs"][0]["error"], "the scenario cannot be placed");
  EXPECT_EQ(o["failed"]["jobs"][0]["attempts"], 3);
}

TEST_F(ServeApi, CellsAreExactlyQueryCells) {
  auto r = server_->get("/api/db/0/cells");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  const Captured q = run({"query", "cells", "--db", db_, "--format", "json"});
  ASSERT_EQ(q.exit_code, 0);
  EXPECT_EQ(r->body, q.out);
}

TEST_F(ServeApi, HeatmapCellsCarryQueryCellsNumbers) {
  const json cells = query("cells");
  for (int groups : {2, 3}) {
    const json h =
        server_->get_json("/api/db/0/heatmap?x=vl2&y=vr2&fix=groups=" + std::to_string(groups));
    EXPECT_EQ(h["x"]["values"], (json{-1.0, 0.0, 1.0}));
    EXPECT_EQ(h["fixed"], (json{{"groups", groups}}));
    EXPECT_TRUE(h["diagonal"]);
    EXPECT_EQ(h["colours"].size(), 10u);
    const size_t want = groups == 2 ? 9 : 9;  // job 35 failed, but its cell has seed 1
    ASSERT_EQ(h["cells"].size(), want);
    double best_mean = INFINITY;
    json best;
    for (const json& c : h["cells"]) {
      const double x = h["x"]["values"][c["ix"].get<size_t>()];
      const double y = h["y"]["values"][c["iy"].get<size_t>()];
      json row;
      for (const json& r : cells) {
        if (r["vl2"] == x && r["vr2"] == y && r["groups"] == groups) row = r;
      }
      ASSERT_TRUE(row.is_object()) << c;
      for (const char* k : {"n", "mean_cost", "std_cost", "sem_cost", "min_cost", "mean_pc"}) {
        EXPECT_EQ(c[k], row[k]) << k << " at " << x << ", " << y;
      }
      EXPECT_NEAR(c["ln_mean_cost"].get<double>(), std::log(row["mean_cost"].get<double>()), 1e-12);
      if (row["mean_cost"].get<double>() < best_mean) {
        best_mean = row["mean_cost"];
        best = {{"ix", c["ix"]}, {"iy", c["iy"]}};
      }
    }
    EXPECT_EQ(h["best"], best);
  }
  // The other axes: any two, the third pinned.
  const json h = server_->get_json("/api/db/0/heatmap?x=groups&y=vl2&fix=vr2=0");
  EXPECT_EQ(h["x"]["column"], "groups");
  EXPECT_FALSE(h["diagonal"]);
  EXPECT_EQ(h["cells"].size(), 6u);
}

TEST_F(ServeApi, HeatmapBadRequestsSaySo) {
  expect_refused("/api/db/0/heatmap", 400, "pin it with fix=groups=2");
  expect_refused("/api/db/0/heatmap?x=nope&fix=groups=2", 400, "has no axis \"nope\"");
  expect_refused("/api/db/0/heatmap?fix=groups=7", 400, "has no value 7");
  expect_refused("/api/db/0/heatmap?fix=groups=two", 400, "is not a number");
  expect_refused("/api/db/0/heatmap?fix=groups", 400, "fix must be AXIS=VALUE");
  expect_refused("/api/db/0/heatmap?x=vl2&y=vl2&fix=groups=2", 400, "same axis");
  expect_refused("/api/db/0/heatmap?fix=vl2=0&fix=groups=2", 400, "pins an axis of the heatmap");
  expect_refused("/api/db/0/heatmap?colour=red", 400, "unknown parameter \"colour\"");
  expect_refused("/api/db/0/heatmap?x=vl2&x=vr2", 400, "at most once");
}

TEST_F(ServeApi, AGridSearchHasNoStrategyStates) {
  expect_refused("/api/db/0/strategy", 404,
                 "search \"serve-api-test\" is a grid search: only a method search has strategy "
                 "states.");
}

TEST_F(ServeApi, CellListsItsSeedsAsQueryJobsDoes) {
  const json jobs = query("jobs");
  const json c = server_->get_json("/api/db/0/cell?vl2=1&vr2=1&groups=3");
  EXPECT_EQ(c["cell"], (json{{"vl2", 1.0}, {"vr2", 1.0}, {"groups", 3}}));
  EXPECT_TRUE(c["series"]);
  ASSERT_EQ(c["jobs"].size(), 2u);
  int with_result = 0;
  for (const json& j : c["jobs"]) {
    if (j["id"] == 35) {
      EXPECT_EQ(j["state"], "failed");
      EXPECT_EQ(j["error"], "the scenario cannot be placed");
      EXPECT_FALSE(j.contains("cost"));
      continue;
    }
    for (const json& q : jobs) {
      if (q["id"] == j["id"]) {
        ++with_result;
        for (const char* k : {"seed", "cost", "d", "u", "pc", "wall_seconds", "worker"}) {
          EXPECT_EQ(j[k], q[k]) << k;
        }
      }
    }
  }
  EXPECT_EQ(with_result, 1);
  EXPECT_EQ(c["stats"]["n"], 1);
  EXPECT_TRUE(c["stats"]["sem_cost"].is_null());

  expect_refused("/api/db/0/cell?vl2=1&groups=3", 400, "vr2 is missing");
  expect_refused("/api/db/0/cell?vl2=0.5&vr2=-1&groups=3", 400, "has no value 0.5");
  expect_refused("/api/db/0/cell?vl2=1&vr2=-1&groups=3&speed=2", 400, "has no axis \"speed\"");
}

TEST_F(ServeApi, JobHasItsScenarioResultAndSeries) {
  const json jobs = query("jobs");
  const json j = server_->get_json("/api/db/0/job/4");
  EXPECT_EQ(j["id"], 4);
  EXPECT_EQ(j["key"], "controller.vl2=-1;controller.vr2=0;groups=2;seed=1");
  EXPECT_EQ(j["values"], (json{{"vl2", -1.0}, {"vr2", 0.0}, {"groups", 2}}));
  EXPECT_EQ(j["state"], "done");
  EXPECT_EQ(j["scenario"]["controller"]["vr2"], 0.0);
  EXPECT_EQ(j["scenario"]["groups"], 2);
  EXPECT_EQ(j["result"]["cost"], jobs[4]["cost"]);
  EXPECT_EQ(j["result"]["steps"], 600);
  EXPECT_EQ(j["result"]["groups"]["pc"].size(), 2u);
  EXPECT_EQ(j["series_every"], 10.0);
  EXPECT_EQ(j["series"]["t"], (json{0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0}));
  // The last series row is the final state the result holds.
  EXPECT_EQ(j["series"]["pc"].back(), j["result"]["pc"]);
  EXPECT_EQ(j["series"]["d"].back(), j["result"]["d"]);

  const json failed = server_->get_json("/api/db/0/job/35");
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_TRUE(failed["result"].is_null());
  EXPECT_TRUE(failed["series"]["t"].empty());

  expect_refused("/api/db/0/job/36", 404, "has no job 36");
  expect_refused("/api/db/0/job/abc", 400, "the job id must be a non-negative whole number");
  expect_refused("/api/db/0/job/-1", 400, "non-negative whole number");
  expect_refused("/api/db/0/job/1?full=1", 400, "unknown parameter \"full\"");
  expect_refused("/api/db/1/overview", 404, "no database 1");
  expect_refused("/api/db/x/overview", 400, "the database number");
}

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const std::string& png) {
  auto be32 = [&](size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) |
           (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  if (png.size() < 24 || png.compare(1, 3, "PNG") != 0) return {0, 0};
  return {be32(16), be32(20)};
}

TEST_F(ServeApi, SnapshotIsDrawnOnRequestAndCached) {
  auto a = server_->get("/api/db/0/job/4/snapshot.png?at=0,30,60&size=100");
  ASSERT_TRUE(a);
  ASSERT_EQ(a->status, 200) << a->body;
  EXPECT_EQ(a->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(png_size(a->body), std::make_pair(300, 100));
  auto b = server_->get("/api/db/0/job/4/snapshot.png?at=60,0,30&size=100");  // same set
  ASSERT_TRUE(b);
  EXPECT_EQ(b->body, a->body);
  auto other = server_->get("/api/db/0/job/5/snapshot.png?at=0,30,60&size=100");
  ASSERT_TRUE(other);
  EXPECT_NE(other->body, a->body);  // another seed's arena
  auto fallback = server_->get("/api/db/0/job/4/snapshot.png");
  ASSERT_TRUE(fallback);
  EXPECT_EQ(png_size(fallback->body), std::make_pair(4 * 220, 220));  // 0, T/4, T/2, T

  expect_refused("/api/db/0/job/4/snapshot.png?at=0.05", 400, "multiples of 0.1");
  expect_refused("/api/db/0/job/4/snapshot.png?at=61", 400, "after the end of the run");
  expect_refused("/api/db/0/job/4/snapshot.png?at=-1", 400, "multiples of 0.1");
  expect_refused("/api/db/0/job/4/snapshot.png?at=0,1,2,3,4,5,6,7,8", 400, "at most 8 times");
  expect_refused("/api/db/0/job/4/snapshot.png?size=10", 400, "size must be 64 to 600");
  expect_refused("/api/db/0/job/4/snapshot.png?zoom=2", 400, "unknown parameter \"zoom\"");
  expect_refused("/api/db/0/job/99/snapshot.png", 404, "has no job 99");
}

TEST_F(ServeApi, PageAndScriptsAreCompiledIn) {
  auto page = server_->get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("<script src=\"/app.js\">"), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'self'"),
            std::string::npos);
  for (const char* asset : {"/app.js", "/style.css", "/favicon.svg"}) {
    auto r = server_->get(asset);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << asset;
    EXPECT_GT(r->body.size(), 100u) << asset;
  }
  // Nothing the page loads comes from elsewhere.
  EXPECT_EQ(page->body.find("http"), std::string::npos);
}

TEST_F(ServeApi, NoPathReachesTheFilesystem) {
  for (const char* line :
       {"GET /../../../../etc/passwd HTTP/1.1", "GET /%2e%2e/%2e%2e/%2e%2e/etc/passwd HTTP/1.1",
        "GET /..%2f..%2f..%2fetc%2fpasswd HTTP/1.1", "GET /app.js/../../../etc/passwd HTTP/1.1",
        "GET /api/db/0/../../../../etc/passwd HTTP/1.1", "GET //etc/passwd HTTP/1.1",
        "GET /api/db/..%2f..%2fetc%2fpasswd/overview HTTP/1.1"}) {
    const std::string response = server_->raw(line);
    ASSERT_FALSE(response.empty()) << line;
    const int status = std::stoi(response.substr(9, 3));
    EXPECT_GE(status, 400) << line << "\n" << response;
    EXPECT_LT(status, 500) << line << "\n" << response;
    EXPECT_EQ(response.find("root:"), std::string::npos) << line;
  }
  expect_refused("/api/nothing", 404, "is not an endpoint");
  auto r = server_->get("/etc/passwd");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(r->body, "nothing here: /etc/passwd is not a page of the dashboard.\n");
}

TEST_F(ServeApi, OnlyGetAndOnlyLoopbackNames) {
  httplib::Client client("127.0.0.1", server_->port());
  for (const std::string method : {"POST", "PUT", "DELETE"}) {
    auto r = method == "POST"  ? client.Post("/api/dbs", "{}", "application/json")
             : method == "PUT" ? client.Put("/api/db/0/overview", "", "text/plain")
                               : client.Delete("/api/dbs");
    ASSERT_TRUE(r) << method;
    EXPECT_EQ(r->status, 405) << method;
    EXPECT_NE(r->body.find("the dashboard is read-only: " + method), std::string::npos) << r->body;
  }
  // A page elsewhere that rebinds its own name to 127.0.0.1 sends that name as Host.
  auto r = server_->get("/api/dbs", {{"Host", "attacker.example:8080"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(r->body.find("serves loopback only"), std::string::npos);
  auto ok = server_->get("/api/dbs", {{"Host", "localhost:" + std::to_string(server_->port())}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
}

TEST_F(ServeApi, TheDatabaseIsLeftAsItWas) {
  server_.reset();
  const std::string before = test::read_file(db_);
  {
    Server s({"--db", db_}, *dir_ / "serve2.log");
    for (const char* path :
         {"/api/dbs", "/api/db/0/overview", "/api/db/0/cells", "/api/db/0/heatmap?fix=groups=3",
          "/api/db/0/cell?vl2=0&vr2=0&groups=2", "/api/db/0/job/3",
          "/api/db/0/job/3/snapshot.png?at=10"}) {
      auto r = s.get(path);
      ASSERT_TRUE(r);
      EXPECT_EQ(r->status, 200) << path;
    }
  }
  EXPECT_EQ(test::read_file(db_), before);
}

TEST_F(ServeApi, AnExtensionWhileServingIsPickedUp) {
  // A copy of the store, extended by a coordinator run (one more seed) while serve reads it.
  const std::string copy = dir_->file("extended.db");
  std::filesystem::copy_file(db_, copy, std::filesystem::copy_options::overwrite_existing);
  Server s({"--db", copy}, *dir_ / "serve-extend.log");
  EXPECT_EQ(s.get_json("/api/db/0/overview")["counts"]["total"], kJobs);
  std::string spec = kSpec;
  spec.replace(spec.find("\"seeds\": 2"), 10, "\"seeds\": 3");
  test::write_file(*dir_ / "spec3.json", spec);
  const Captured run = test::run_captured({"run", "--spec", dir_->file("spec3.json"), "--db", copy,
                                           "--threads", "2", "--progress", "none"},
                                          dir_->path());
  ASSERT_EQ(run.exit_code, 4) << run.err;  // job 35 is still failed: some jobs failed for good
  const json o = s.get_json("/api/db/0/overview");
  EXPECT_EQ(o["counts"]["total"], kJobs * 3 / 2);
  EXPECT_EQ(o["counts"]["done"], kJobs * 3 / 2 - 1);
  EXPECT_EQ(o["provenance"].size(), 2u);
  EXPECT_EQ(o["provenance"][1]["event"], "extend");
  const json h = s.get_json("/api/db/0/heatmap?fix=groups=2");
  ASSERT_EQ(h["cells"].size(), 9u);
  for (const json& c : h["cells"]) EXPECT_EQ(c["n"], 3);
  const json c = s.get_json("/api/db/0/cell?vl2=0&vr2=0&groups=2");
  EXPECT_EQ(c["jobs"].size(), 3u);
  EXPECT_EQ(c["stats"]["n"], 3);
}

TEST_F(ServeApi, TokenIsRequiredOnTheApiWhenGiven) {
  Server s({"--db", db_, "--token", kToken}, *dir_ / "serve-token.log");
  auto none = s.get("/api/dbs");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_NE(none->body.find("needs its token"), std::string::npos);
  EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer");
  auto wrong = s.get("/api/dbs", {{"Authorization", "Bearer " + kToken + "x"}});
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_NE(wrong->body.find("the token is wrong"), std::string::npos);
  auto prefix = s.get("/api/db/0/overview?token=" + kToken.substr(0, 10));
  ASSERT_TRUE(prefix);
  EXPECT_EQ(prefix->status, 401);
  auto bearer = s.get("/api/db/0/overview", {{"Authorization", "Bearer " + kToken}});
  ASSERT_TRUE(bearer);
  EXPECT_EQ(bearer->status, 200);
  auto param = s.get("/api/db/0/job/2/snapshot.png?at=0&size=64&token=" + kToken);
  ASSERT_TRUE(param);
  EXPECT_EQ(param->status, 200);
  EXPECT_EQ(png_size(param->body), std::make_pair(64, 64));
  // The page holds no data: it loads without the token and asks for it on every API call.
  auto page = s.get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
}

TEST_F(ServeApi, BindRuleAndBadOptionsAreRefusedWithASentence) {
  auto refused = [&](const std::vector<std::string>& args, const std::string& needle) {
    const Captured o = run(args);
    EXPECT_EQ(o.exit_code, 2) << o.out << o.err;
    EXPECT_NE(o.err.find(needle), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  };
  refused({"serve", "--db", db_, "--bind", "0.0.0.0:0"}, "without --token");
  refused({"serve", "--db", db_, "--bind", "192.0.2.1:8080"}, "refusing to serve 192.0.2.1:8080");
  refused({"serve", "--db", db_, "--bind", "0.0.0.0:0", "--token", "short"},
          "at least 16 characters");
  refused({"serve", "--db", db_, "--token", kToken, "--insecure"}, "contradict");
  refused({"serve", "--db", db_, "--bind", "localhost"}, "--bind must be HOST:PORT");
  refused({"serve", "--db", db_, "--bind", "127.0.0.1:70000"}, "0 (any free port) to 65535");
  refused({"serve", "--db", dir_->file("missing.db")}, "missing.db");
  refused({"serve"}, "--db is required");
  // A port already taken is said so, not a crash.
  const int port = server_->port();
  refused({"serve", "--db", db_, "--bind", "127.0.0.1:" + std::to_string(port)}, "cannot listen");
}

TEST(ServeMethod, BestIsExactlyQueryBest) {
  TempDir dir;
  test::write_file(dir / "method.json", R"({"name": "serve-method-test",
    "scenario": {"groups": 2, "robots_per_group": 4, "arena": 100.0, "duration": 60.0},
    "space": [{"field": "controller.vl2", "min": -1, "max": 1},
              {"field": "controller.vr2", "min": -1, "max": 1}],
    "method": {"name": "random", "budget": 30, "seeds_per_candidate": 3, "batch": 5},
    "seeds": {"first": 1, "count": 100}})");
  const std::string db = dir.file("method.db");
  const Captured run = test::run_captured({"run", "--spec", dir.file("method.json"), "--db", db,
                                           "--threads", "2", "--progress", "none"},
                                          dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  Server s({"--db", db}, dir / "serve.log");
  for (const std::string top : {"0", "3"}) {
    auto r = s.get("/api/db/0/best" + std::string(top == "0" ? "" : "?top=" + top));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    const Captured q = test::run_captured(
        {"query", "best", "--db", db, "--format", "json", "--top", top}, dir.path());
    ASSERT_EQ(q.exit_code, 0) << q.err;
    EXPECT_EQ(r->body, q.out) << top;
  }
  EXPECT_EQ(json::parse(s.get("/api/db/0/best")->body).size(), 10u);  // 30 runs, 3 seeds each
  EXPECT_EQ(s.get_json("/api/db/0/overview")["spec"]["method"]["name"], "random");
  auto bad = s.get("/api/db/0/best?top=x");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("top must be a non-negative whole number"), std::string::npos);
}

// A small method search of `method` over (vl2, vr2), run to its end by `swarmgrid run`.
std::string method_store(const TempDir& dir, const std::string& method) {
  test::write_file(dir / (method + ".json"), R"({"name": "serve-)" + method + R"(",
    "scenario": {"groups": 2, "robots_per_group": 3, "arena": 100.0, "duration": 5.0},
    "space": [{"field": "controller.vl2", "min": -1, "max": 1},
              {"field": "controller.vr2", "min": -0.5, "max": 1}],
    "method": {"name": ")" + method + R"(", "budget": 400},
    "seeds": {"first": 1, "count": 1000}})");
  const std::string db = dir.file(method + ".db");
  const Captured run = test::run_captured({"run", "--spec", dir.file(method + ".json"), "--db", db,
                                           "--threads", "2", "--progress", "none"},
                                          dir.path());
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return db;
}

// Every stored step (strategy_states, read here with plain SQL) as /strategy lists it: the
// row's columns, and the summary against the raw state: the CMA-ES mean and spread in the
// space's units, σ, C's diagonal, eigenvalues with C's trace and Frobenius norm; a race's
// candidates, survivors (best first) and elites.
void expect_steps_match(const json& page, const std::string& db, int64_t from) {
  test::SqlFile sql(db);
  const auto rows = sql.rows(
      "SELECT step, first_job, jobs, finished, simulations_used, COALESCE(best_candidate, -1), "
      "state_json FROM strategy_states WHERE step >= " +
      std::to_string(from) + " ORDER BY step");
  ASSERT_EQ(page["steps"].size(), std::min<size_t>(rows.size(), page["limit"].get<size_t>()));
  const std::vector<double> lo = {-1, -0.5}, hi = {1, 1};
  for (size_t i = 0; i < page["steps"].size(); ++i) {
    const json& step = page["steps"][i];
    const json raw = json::parse(rows[i][6]);
    SCOPED_TRACE("step " + rows[i][0]);
    EXPECT_EQ(step["step"], std::stoll(rows[i][0]));
    EXPECT_EQ(step["first_job"], std::stoll(rows[i][1]));
    EXPECT_EQ(step["jobs"], std::stoll(rows[i][2]));
    EXPECT_EQ(step["finished"], rows[i][3] == "1");
    EXPECT_EQ(step["simulations_used"], std::stoll(rows[i][4]));
    EXPECT_EQ(step["best_candidate"],
              rows[i][5] == "-1" ? json(nullptr) : json(std::stoll(rows[i][5])));
    const json& s = step["state"];
    EXPECT_EQ(s["method"], raw["method"]);
    EXPECT_EQ(s["used"], raw["used"]);
    EXPECT_EQ(s["best"], raw["best"]["id"] == -1 ? json(nullptr) : raw["best"]);
    if (raw["method"] == "cmaes") {
      const json& c = raw["cmaes"];
      EXPECT_EQ(s["phase"], c["phase"]);
      EXPECT_EQ(s["generation"], c["generation"]);
      EXPECT_EQ(s["sigma"], c["sigma"]);
      double trace = 0, frobenius = 0, eigen_sum = 0, eigen_squares = 0;
      for (size_t d = 0; d < 2; ++d) {
        const double m = c["mean"][d], cdd = c["covariance"][d][d], sigma = c["sigma"];
        EXPECT_EQ(s["mean"][d].get<double>(), lo[d] + (hi[d] - lo[d]) * m);
        EXPECT_EQ(s["covariance_diagonal"][d].get<double>(), cdd);
        EXPECT_EQ(s["sd"][d].get<double>(), sigma * std::sqrt(cdd) * (hi[d] - lo[d]));
        trace += cdd;
        for (size_t e = 0; e < 2; ++e) {
          frobenius += c["covariance"][d][e].get<double>() * c["covariance"][d][e].get<double>();
        }
        eigen_sum += s["eigenvalues"][d].get<double>();
        eigen_squares += s["eigenvalues"][d].get<double>() * s["eigenvalues"][d].get<double>();
      }
      EXPECT_LE(s["eigenvalues"][0], s["eigenvalues"][1]);
      EXPECT_NEAR(eigen_sum, trace, 1e-12 * trace);
      EXPECT_NEAR(eigen_squares, frobenius, 1e-10 * frobenius);
    }
    const json* race = raw["method"] == "race"                           ? &raw["race"]["race"]
                       : raw["cmaes"].value("phase", "") == "final race" ? &raw["cmaes"]["race"]
                                                                         : nullptr;
    if (race == nullptr) {
      EXPECT_TRUE(s["race"].is_null()) << s;
      continue;
    }
    int64_t alive = 0;
    for (const auto& a : (*race)["alive"]) alive += a.get<int>();
    EXPECT_EQ(s["race"]["candidates"], (*race)["ids"].size());
    EXPECT_EQ(s["race"]["alive"], alive);
    EXPECT_EQ(s["race"]["used"], (*race)["used"]);
    EXPECT_EQ(s["race"]["survivors"].size(), std::min<int64_t>(alive, 20));
    double previous = -INFINITY;
    for (const json& survivor : s["race"]["survivors"]) {
      size_t k = 0;
      while (k < (*race)["ids"].size() && (*race)["ids"][k] != survivor["id"]) ++k;
      ASSERT_LT(k, (*race)["ids"].size()) << survivor;
      EXPECT_EQ((*race)["alive"][k], 1) << survivor;
      EXPECT_EQ(survivor["seeds"], (*race)["costs"][k].size());
      if (!survivor["mean_cost"].is_null()) {
        EXPECT_GE(survivor["mean_cost"].get<double>(), previous);
        previous = survivor["mean_cost"];
      }
    }
    if (raw["method"] == "race") {
      EXPECT_EQ(s["generation"], raw["race"]["iteration"]);
      ASSERT_EQ(s["elites"].size(), raw["race"]["elites"].size());
      for (size_t e = 0; e < s["elites"].size(); ++e) {
        EXPECT_EQ(s["elites"][e], raw["race"]["elites"][e]["id"]);
      }
    }
  }
}

TEST(ServeMethod, StrategyListsEveryStepsStateSummarised) {
  TempDir dir;
  const std::string cmaes = method_store(dir, "cmaes");
  const std::string race = method_store(dir, "race");
  Server s({"--db", cmaes, "--db", race}, dir / "serve.log");
  for (const auto& [n, db] : {std::pair{0, cmaes}, std::pair{1, race}}) {
    const std::string base = "/api/db/" + std::to_string(n) + "/strategy";
    const json all = s.get_json(base);
    SCOPED_TRACE(db);
    EXPECT_EQ(all["total"], test::SqlFile(db).scalar("SELECT COUNT(*) FROM strategy_states"));
    EXPECT_GE(all["total"], 5);
    EXPECT_EQ(all["from"], 0);
    EXPECT_EQ(all["limit"], 100);
    ASSERT_EQ(all["space"].size(), 2u);
    EXPECT_EQ(all["space"][1],
              (json{{"column", "vr2"}, {"field", "controller.vr2"}, {"min", -0.5}, {"max", 1.0}}));
    expect_steps_match(all, db, 0);
    // A page: from a step on, at most `limit` steps; past the end, none.
    const json page = s.get_json(base + "?from=2&limit=3");
    EXPECT_EQ(page["total"], all["total"]);
    expect_steps_match(page, db, 2);
    EXPECT_EQ(page["steps"].size(), 3u);
    EXPECT_TRUE(s.get_json(base + "?from=100000")["steps"].empty());
  }
  const json c = s.get_json("/api/db/0/strategy");
  bool final_race = false;
  for (const json& step : c["steps"]) final_race |= step["state"]["phase"] == "final race";
  EXPECT_TRUE(final_race) << "the budget reaches CMA-ES's final race";
  for (const auto& [query, sentence] :
       {std::pair{"?limit=0", "limit must be 1 to 1000, not 0."},
        std::pair{"?limit=1001", "limit must be 1 to 1000, not 1001."},
        std::pair{"?from=-1", "from must be a non-negative whole number, not \"-1\"."},
        std::pair{"?step=1", "unknown parameter \"step\" (strategy takes from, limit)."}}) {
    const json e = s.get_json("/api/db/0/strategy" + std::string(query), 400);
    EXPECT_EQ(e["error"], sentence) << query;
  }
}

TEST(ServeBind, LoopbackIsDefaultAndOtherAddressesNeedATokenOrInsecure) {
  using serve::bind_refusal;
  using serve::parse_bind;
  serve::ServeOptions o;
  EXPECT_TRUE(parse_bind(o.bind).loopback);
  for (const char* a : {"127.0.0.1:1", "127.8.9.10:80", "[::1]:8080", "localhost:0"}) {
    EXPECT_TRUE(parse_bind(a).loopback) << a;
    EXPECT_EQ(bind_refusal(parse_bind(a), o), "") << a;
  }
  for (const char* a : {"0.0.0.0:8080", "[::]:8080", "10.0.0.5:80", "example.org:80"}) {
    const auto b = parse_bind(a);
    EXPECT_FALSE(b.loopback) << a;
    EXPECT_NE(bind_refusal(b, o), "") << a;
    serve::ServeOptions insecure;
    insecure.insecure = true;
    EXPECT_EQ(bind_refusal(b, insecure), "") << a;
    serve::ServeOptions with_token;
    with_token.token = kToken;
    EXPECT_EQ(bind_refusal(b, with_token), "") << a;
  }
  for (const char* a :
       {"", ":80", "127.0.0.1", "127.0.0.1:", "127.0.0.1:x", "[::1]8080", "::1:80"}) {
    EXPECT_THROW(parse_bind(a), std::invalid_argument) << a;
  }
}

}  // namespace
}  // namespace swarmgrid
