// Hostile peers against a live coordinator: raw DEALER sockets send
// garbage frames, oversized messages, wrong protocol versions, results for jobs never leased,
// non-finite metrics, and a flood of READY from 200 fake workers, while a real worker runs the
// search. The coordinator must keep serving it, store nothing from the bad peers, and log each
// kind of trouble rate-limited rather than once per message.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "process.h"
#include "proto/codec.h"
#include "proto/wire.h"
#include "sql.h"

namespace swarmgrid::test {
namespace {

void send_frames(zmq::socket_t& s, const std::vector<std::string>& frames) {
  for (size_t i = 0; i < frames.size(); ++i) {
    s.send(zmq::buffer(frames[i]),
           i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::dontwait);
  }
}

std::unique_ptr<zmq::socket_t> dealer(zmq::context_t& context, const std::string& endpoint) {
  auto s = std::make_unique<zmq::socket_t>(context, zmq::socket_type::dealer);
  s->set(zmq::sockopt::linger, 0);
  s->connect(endpoint);
  return s;
}

// The first message within `timeout_ms`, decoded, or nothing.
std::optional<proto::Message> receive(zmq::socket_t& s, int timeout_ms) {
  zmq_pollitem_t items[] = {{s.handle(), 0, ZMQ_POLLIN, 0}};
  if (zmq_poll(items, 1, timeout_ms) <= 0) return std::nullopt;
  proto::Envelope envelope;
  if (!proto::receive(s, false, envelope)) return std::nullopt;
  return proto::decode(envelope.frames);
}

proto::Ready ready(const std::string& name) {
  proto::Ready r;
  r.sim_version = 0;  // filled below from a real READY's expectations
  r.host = "fake";
  r.worker = name;
  r.threads = 1;
  return r;
}

TEST(Hostile, CoordinatorKeepsServingARealWorkerAndStoresNothingFromBadPeers) {
  TempDir dir;
  const auto db = dir / "search.db";
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  Process coordinator({"coordinator", "--preset", "test-small", "--db", db.string(), "--bind",
                       endpoint, "--progress", "lines", "--heartbeat-ms", "200"},
                      dir / "coordinator.log");
  ASSERT_TRUE(eventually([&] { return coordinator.log().find("listening") != std::string::npos; }))
      << coordinator.log();
  zmq::context_t context(1);

  // A registered fake worker (the right versions) that reports results it was never leased.
  auto liar = dealer(context, endpoint);
  proto::Ready liar_ready = ready("liar");
  // The real sim_version: ask as a wrong one first and read it from the refusal? Simpler: the
  // coordinator accepts the version `swarmgrid --version` builds with, which REFUSE names.
  proto::send(*liar, liar_ready);
  auto answer = receive(*liar, 5000);
  ASSERT_TRUE(answer.has_value());
  if (const auto* refuse = std::get_if<proto::Refuse>(&*answer)) {
    // "... differs from this search's sim_version N; ..."
    const std::string& reason = refuse->reason;
    const auto at = reason.find("sim_version ");
    ASSERT_NE(at, std::string::npos) << reason;
    liar_ready.sim_version = std::stoi(reason.substr(at + 12));
    liar = dealer(context, endpoint);
    proto::send(*liar, liar_ready);
    answer = receive(*liar, 5000);
    ASSERT_TRUE(answer.has_value());
  }
  ASSERT_TRUE(std::holds_alternative<proto::Welcome>(*answer));

  proto::Result fake;
  fake.lease = proto::Lease{0, 42};
  fake.seed = 1;
  fake.sim_version = liar_ready.sim_version;
  fake.cost = 0.5;
  const proto::Frames result_frames = proto::encode(fake);
  auto with_cost = [&](const std::string& cost) {
    std::string body = result_frames.body;
    const auto at = body.find("0.5");
    EXPECT_NE(at, std::string::npos) << body;
    body.replace(at, 3, cost);
    return std::vector<std::string>{result_frames.type, body};
  };

  auto garbage = dealer(context, endpoint);
  auto old_version = dealer(context, endpoint);
  auto stranger = dealer(context, endpoint);  // never registered
  auto big = dealer(context, endpoint);
  for (int round = 0; round < 50; ++round) {
    send_frames(*garbage, {"\xff\xfe garbage"});
    send_frames(*garbage, {"READY", "{not json"});
    send_frames(*garbage, {"RESULT", std::string(100, '[')});
    send_frames(*garbage, {"NO-SUCH-TYPE", "{}", "extra"});
    proto::send(*old_version, liar_ready, {}, 99);
    proto::send(*liar, fake);  // never leased
    send_frames(*liar, with_cost("NaN"));
    send_frames(*liar, with_cost("1e999"));
    send_frames(*liar, with_cost("-1e999"));
    proto::send(*stranger, fake);
  }
  // Larger than ZMQ_MAXMSGSIZE: libzmq drops the connection before the coordinator sees it.
  send_frames(*big, {"RESULT", std::string(3 << 20, ' ')});
  EXPECT_TRUE(receive(*old_version, 5000).has_value()) << "a wrong version is answered (REFUSE)";

  // A flood: 200 fake workers register (twice each) and never ask for work or answer.
  std::vector<std::unique_ptr<zmq::socket_t>> flood;
  for (int i = 0; i < 200; ++i) {
    flood.push_back(dealer(context, endpoint));
    proto::send(*flood.back(), ready("fake" + std::to_string(i)));
    proto::Ready good = ready("flood" + std::to_string(i));
    good.sim_version = liar_ready.sim_version;
    proto::send(*flood.back(), good);
    proto::send(*flood.back(), good);
  }

  // The real worker finishes the search in spite of them.
  Process real({"worker", "--connect", endpoint, "--threads", "2", "--name", "real",
                "--heartbeat-ms", "200", "--backoff-initial-ms", "200", "--patience", "60s"},
               dir / "worker.log");
  EXPECT_EQ(real.wait(), 0) << real.log();
  EXPECT_EQ(coordinator.wait(), 0) << coordinator.log();
  flood.clear();

  const SqlFile h(db);
  const int64_t jobs = h.scalar("SELECT count(*) FROM jobs");
  EXPECT_GT(jobs, 0);
  EXPECT_EQ(h.scalar("SELECT count(*) FROM results"), jobs);
  EXPECT_EQ(h.scalar("SELECT count(DISTINCT job_id) FROM results"), jobs);
  EXPECT_EQ(h.scalar("SELECT count(*) FROM results WHERE worker <> 'real'"), 0);
  EXPECT_EQ(h.scalar("SELECT count(*) FROM results WHERE cost <> cost OR abs(cost) > 1e308"), 0);

  // Each kind is logged, and rate-limited: a few lines in the run, not one per message.
  const std::string log = coordinator.log();
  const int seconds_bound = 30;  // the run takes seconds; 1 line per 5 s per kind at most
  for (const char* kind :
       {"ignored a malformed message", "refused worker", "late or duplicate result for job"}) {
    const int n = count_of(log, kind);
    EXPECT_GE(n, 1) << kind << " in:\n" << log;
    EXPECT_LE(n, 1 + seconds_bound / 5) << kind << " in:\n" << log;
  }
  EXPECT_LE(count_of(log, " joined with "), 20 * (1 + seconds_bound / 5)) << log;
}

}  // namespace
}  // namespace swarmgrid::test
