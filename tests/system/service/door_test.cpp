// The coordinator's door, against a live `swarmgrid coordinator`: fake workers (raw DEALER
// sockets speaking the protocol) that hold real leases send results the simulator could not have
// produced for their job, messages with unknown fields or types, and registrations with bad or
// taken names. Each bad result is refused and answered with an ERROR naming the field, becomes a
// failed attempt with that sentence in jobs.error, and never reaches the results table; a real
// worker then finishes the search.

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "process.h"
#include "proto/codec.h"
#include "proto/wire.h"
#include "sim/version.h"
#include "sql.h"
#include "worker/worker.h"

namespace swarmgrid::test {
namespace {

// 2 groups, a time series every 1 s over 3 s (rows at t = 0, 1, 2, 3), 8 jobs.
const char* kDoorSpec = R"({"name": "door",
  "scenario": {"groups": 2, "robots_per_group": 3, "arena": 100.0, "duration": 3.0},
  "axes": [{"field": "controller.vl2", "values": [-0.5, 0.5]}],
  "seeds": 4, "series_every": 1.0})";

class FakeWorker {
 public:
  FakeWorker(zmq::context_t& context, const std::string& endpoint) {
    socket_ = std::make_unique<zmq::socket_t>(context, zmq::socket_type::dealer);
    socket_->set(zmq::sockopt::linger, 0);
    socket_->connect(endpoint);
  }

  void send(const proto::Message& m, int protocol = proto::kProtocolVersion) {
    proto::send(*socket_, m, {}, protocol);
  }
  void send_frames(const std::string& type, const std::string& body) {
    socket_->send(zmq::buffer(type), zmq::send_flags::sndmore);
    socket_->send(zmq::buffer(body), zmq::send_flags::none);
  }

  // The next message other than HEARTBEAT within `timeout_ms`.
  std::optional<proto::Message> next(int timeout_ms = 5000) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < until) {
      zmq_pollitem_t items[] = {{socket_->handle(), 0, ZMQ_POLLIN, 0}};
      if (zmq_poll(items, 1, 50) <= 0) continue;
      proto::Envelope envelope;
      if (!proto::receive(*socket_, false, envelope)) continue;
      proto::Message m = proto::decode(envelope.frames);
      if (!std::holds_alternative<proto::Heartbeat>(m)) return m;
    }
    return std::nullopt;
  }

  // Waits, heartbeating as a live worker does (the test coordinator's liveness is 1 s).
  void idle(std::chrono::milliseconds how_long) {
    const auto until = std::chrono::steady_clock::now() + how_long;
    while (std::chrono::steady_clock::now() < until) {
      send(proto::Heartbeat{});
      std::this_thread::sleep_for(100ms);
    }
  }

  // READY, and the answer to it.
  std::optional<proto::Message> ready(const std::string& name, const std::string& instance = {}) {
    proto::Ready r;
    r.sim_version = sim::kSimVersion;
    r.host = "door-test";
    r.worker = name;
    r.threads = 1;
    r.instance = instance;
    send(r);
    return next();
  }

  // A lease of one job.
  std::optional<proto::Job> lease() {
    send(proto::Request{1});
    auto m = next();
    if (!m || !std::holds_alternative<proto::Job>(*m)) return std::nullopt;
    return std::get<proto::Job>(*m);
  }

 private:
  std::unique_ptr<zmq::socket_t> socket_;
};

std::string error_text(const std::optional<proto::Message>& m) {
  if (!m) return "(no answer)";
  if (const auto* e = std::get_if<proto::Error>(&*m)) return "ERROR " + e->error;
  if (const auto* r = std::get_if<proto::Refuse>(&*m)) return "REFUSE " + r->reason;
  return std::string("a ") + proto::type_name(*m);
}

struct Door : ::testing::Test {
  void SetUp() override {
    write_file(dir / "door.json", kDoorSpec);
    coordinator =
        Process({"coordinator", "--spec", (dir / "door.json").string(), "--db", db.string(),
                 "--bind", endpoint, "--progress", "lines", "--heartbeat-ms", "200"},
                dir / "coordinator.log");
    ASSERT_TRUE(eventually([&] {
      return coordinator.log().find("listening") != std::string::npos;
    })) << coordinator.log();
  }

  std::string job_error(int64_t job) {
    const auto rows = SqlFile(db).rows("SELECT error FROM jobs WHERE id = " + std::to_string(job));
    return rows.empty() ? "" : rows[0][0];
  }

  TempDir dir;
  std::filesystem::path db = dir / "door.db";
  std::string endpoint = "ipc://" + (dir / "door.sock").string();
  Process coordinator;
  zmq::context_t context{1};
};

TEST_F(Door, EveryBadResultIsRefusedToldAndFailedAndNothingIsStored) {
  struct Case {
    const char* name;
    std::function<void(proto::Result&)> spoil;
    std::string field;  // what the refusal must say
  };
  const std::vector<Case> cases = {
      {"pc-7", [](proto::Result& r) { r.pc = 7; }, "RESULT field 'pc' is 7, not in [0, 1]"},
      {"d-minus-5", [](proto::Result& r) { r.d = -5; },
       "RESULT field 'd' is -5, not a number >= 0"},
      {"wall-minus-1", [](proto::Result& r) { r.wall_seconds = -1; },
       "RESULT field 'wall_seconds' is -1, not a number >= 0"},
      {"short-series", [](proto::Result& r) { r.series.resize(1); },
       "RESULT field 'series' has 1 row, not the 4 due"},
      {"row-at-3.3", [](proto::Result& r) { r.series[3].t = 3.3; },
       "RESULT series row 3 field 't' is 3.3, not 3"},
      {"three-groups", [](proto::Result& r) { r.pc_groups.push_back(0.5); },
       "RESULT field 'pc_groups' has 3 values, not one per group (2 groups)"},
      {"row-groups", [](proto::Result& r) { r.series[2].pc_groups.push_back(0.5); },
       "RESULT series row 2 field 'pc_groups' has 3 values, not one per group (2 groups)"},
      {"no-d-groups", [](proto::Result& r) { r.d_groups.clear(); },
       "RESULT field 'd_groups' has 0 values, not one per group (2 groups)"},
      {"group-pc", [](proto::Result& r) { r.pc_groups[1] = 1.5; },
       "RESULT field 'pc_groups' value 1 is 1.5, not in [0, 1]"},
      {"steps", [](proto::Result& r) { r.steps = 29; },
       "RESULT field 'steps' is 29, not the 30 steps"},
      {"seed", [](proto::Result& r) { r.seed += 1000; }, "RESULT field 'seed' is 10"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    FakeWorker fake(context, endpoint);
    const auto welcome = fake.ready(c.name);
    ASSERT_TRUE(welcome && std::holds_alternative<proto::Welcome>(*welcome)) << error_text(welcome);
    const auto job = fake.lease();
    ASSERT_TRUE(job.has_value());
    // A real result for the job (the built-in worker's runner), then one field spoiled.
    proto::Result result = worker::simulate_job(*job);
    ASSERT_EQ(result.series.size(), 4u);
    c.spoil(result);
    fake.send(result);
    const auto answer = fake.next();
    ASSERT_TRUE(answer && std::holds_alternative<proto::Error>(*answer)) << error_text(answer);
    const auto& told = std::get<proto::Error>(*answer);
    EXPECT_NE(told.error.find(c.field), std::string::npos) << told.error;
    ASSERT_TRUE(told.lease.has_value());
    EXPECT_EQ(*told.lease, job->lease);
    // A failed attempt, its sentence in jobs.error; no result.
    const int64_t id = job->lease.job;
    EXPECT_TRUE(eventually([&] { return job_error(id).find(c.field) != std::string::npos; }))
        << job_error(id);
    EXPECT_NE(job_error(id).find("worker " + std::string(c.name) + " returned an invalid result"),
              std::string::npos)
        << job_error(id);
    EXPECT_EQ(SqlFile(db).scalar("SELECT count(*) FROM results"), 0);
    fake.send(proto::Bye{});
  }

  // The same result unspoiled is accepted: the checks refuse only what is wrong.
  {
    FakeWorker honest(context, endpoint);
    ASSERT_TRUE(honest.ready("honest").has_value());
    const auto job = honest.lease();
    ASSERT_TRUE(job.has_value());
    honest.send(worker::simulate_job(*job));
    EXPECT_TRUE(eventually([&] {
      return SqlFile(db).scalar("SELECT count(*) FROM results WHERE worker = 'honest'") == 1;
    }));
    honest.send(proto::Bye{});
  }

  Process real({"worker", "--connect", endpoint, "--threads", "2", "--name", "real",
                "--heartbeat-ms", "200", "--patience", "60s"},
               dir / "real.log");
  EXPECT_EQ(real.wait(), 0) << real.log();
  // 11 refused results over 8 jobs (each requeued at the front, so one job may take 3 of them
  // and fail for good): exit 0 or 4, but never a stored fake.
  const int code = coordinator.wait();
  EXPECT_TRUE(code == 0 || code == 4) << coordinator.log();
  SqlFile d(db);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results WHERE worker NOT IN ('real', 'honest')"), 0);
  EXPECT_EQ(d.scalar("SELECT count(*) FROM results WHERE pc < 0 OR pc > 1 OR d < 0 OR "
                     "wall_seconds < 0"),
            0);
  EXPECT_EQ(d.scalar("SELECT sum(attempts) FROM jobs"), static_cast<int64_t>(cases.size()));
  EXPECT_GE(count_of(coordinator.log(), "refused the result for job"), 1) << coordinator.log();
}

TEST_F(Door, MalformedMessagesAreToldByFieldAndType) {
  FakeWorker fake(context, endpoint);
  ASSERT_TRUE(fake.ready("sloppy").has_value());
  const auto job = fake.lease();
  ASSERT_TRUE(job.has_value());
  // A RESULT that also carries the job's scenario: refused by name.
  proto::Result result = worker::simulate_job(*job);
  auto body = nlohmann::json::parse(proto::encode(result).body);
  body["scenario"] = job->scenario;
  fake.send_frames("RESULT", body.dump());
  auto answer = fake.next();
  EXPECT_EQ(error_text(answer), "ERROR RESULT has unknown field 'scenario'");
  // Told at most once a second: wait that out before the next one.
  fake.idle(1100ms);
  fake.send_frames("FOO", R"({"protocol": 2})");
  answer = fake.next();
  EXPECT_EQ(error_text(answer), "ERROR unknown message type 'FOO'");
  fake.idle(1100ms);
  fake.send(proto::Welcome{"x", 1000});
  answer = fake.next();
  EXPECT_EQ(error_text(answer), "ERROR WELCOME is a message of the coordinator, not of a worker");
  const std::string log = coordinator.log();
  EXPECT_NE(log.find("RESULT has unknown field 'scenario' (from worker sloppy)"), std::string::npos)
      << log;
  // (The FOO and WELCOME lines fall in the same 5 s as the first: rate-limited, not logged.)
  // A burst is told once; the next ERROR counts what was not told.
  fake.idle(1100ms);
  for (int i = 0; i < 10; ++i) fake.send_frames("FOO", R"({"protocol": 2})");
  EXPECT_EQ(error_text(fake.next()), "ERROR unknown message type 'FOO'");
  EXPECT_FALSE(fake.next(500).has_value()) << "one ERROR a second at most";
  fake.idle(700ms);
  fake.send_frames("BAR", R"({"protocol": 2})");
  EXPECT_EQ(error_text(fake.next()),
            "ERROR unknown message type 'BAR' (and 9 more refusal(s) since the last ERROR)");
  // The lease is still live: the well-formed result is then accepted.
  fake.send(result);
  EXPECT_TRUE(eventually([&] { return SqlFile(db).scalar("SELECT count(*) FROM results") == 1; }));
}

TEST_F(Door, EmptyAndTakenNamesAndVersionOneAreRefusedWithASentence) {
  FakeWorker nameless(context, endpoint);
  auto answer = nameless.ready("");
  EXPECT_EQ(error_text(answer),
            "REFUSE the worker sent an empty name; a worker needs a name (--name), its identity "
            "in the results");

  FakeWorker first(context, endpoint);
  answer = first.ready("node1", "aaaa");
  ASSERT_TRUE(answer && std::holds_alternative<proto::Welcome>(*answer)) << error_text(answer);
  FakeWorker second(context, endpoint);
  answer = second.ready("node1", "bbbb");
  EXPECT_EQ(error_text(answer),
            "REFUSE a worker named node1 is already connected (from host door-test); give every "
            "worker its own --name");
  FakeWorker no_instance(context, endpoint);
  answer = no_instance.ready("node1");
  EXPECT_EQ(error_text(answer).rfind("REFUSE a worker named node1 is already connected", 0), 0u)
      << error_text(answer);

  // The same worker process (same instance) on a new connection keeps its name and its lease.
  const auto job = first.lease();
  ASSERT_TRUE(job.has_value());
  FakeWorker again(context, endpoint);
  answer = again.ready("node1", "aaaa");
  ASSERT_TRUE(answer && std::holds_alternative<proto::Welcome>(*answer)) << error_text(answer);
  again.send(worker::simulate_job(*job));
  EXPECT_TRUE(eventually([&] {
    return SqlFile(db).scalar("SELECT count(*) FROM results WHERE worker = 'node1'") == 1;
  }));

  // A version-1 READY, as a worker of the previous release sends it.
  FakeWorker old(context, endpoint);
  old.send_frames("READY", R"({"protocol": 1, "sim_version": 1, "host": "h", "worker": "old",
                               "threads": 1})");
  answer = old.next();
  EXPECT_EQ(error_text(answer),
            "REFUSE the worker speaks protocol version 1 and this coordinator speaks protocol "
            "version 2; run a worker built from the same release as the coordinator (the "
            "versions are in docs/protocol.md)");
  EXPECT_EQ(SqlFile(db).scalar("SELECT count(*) FROM results WHERE worker <> 'node1'"), 0);
}

}  // namespace
}  // namespace swarmgrid::test
