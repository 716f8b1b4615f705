// The wire codec: every message type round-trips, and the decoder refuses whatever is not a
// message of this protocol with a DecodeError, never another exception.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "proto/codec.h"
#include "proto/wire.h"

namespace swarmgrid::proto {
namespace {

std::vector<Message> samples() {
  Result result;
  result.lease = {42, 0xFFFFFFFFFFFFFFFFull};
  result.seed = 7;
  result.sim_version = 1;
  result.cost = 123456.78901234567;
  result.d = 0.1;
  result.u = 1e-300;
  result.pc = 1.0 / 3.0;
  result.d_groups = {0.1, 0.2, 0.30000000000000004};
  result.u_groups = {1, 2, 3};
  result.pc_groups = {0.5, 0.25, -0.0};
  result.steps = 200;
  result.series = {SeriesRow{0, 1, 2, 3, {0.5}}, SeriesRow{10, 4, 5, 6, {0.75}}};
  result.wall_seconds = 0.001;
  Job job;
  job.lease = {3, 9};
  job.seed = 18446744073709551615ull;
  job.scenario = {{"groups", 3}, {"controller", {{"vl2", -0.9}}}};
  job.series_every = 5;
  return {Ready{1, "host", "host/1", 8},
          Request{3},
          result,
          Error{{1, 2}, "the scenario cannot be placed"},
          Heartbeat{},
          Bye{{{1, 2}, {3, 4}}},
          Welcome{"paper-grid", 1000},
          Refuse{"the worker speaks protocol version 2"},
          job,
          Reconnect{"unknown worker"},
          Done{"search finished"}};
}

TEST(ProtoCodec, EveryMessageRoundTripsBitForBit) {
  for (const Message& m : samples()) {
    const Frames f = encode(m);
    EXPECT_EQ(f.type, type_name(m));
    const Message back = decode(f.type, f.body);
    EXPECT_EQ(back, m) << f.type << " " << f.body;
  }
}

TEST(ProtoCodec, EveryBodyCarriesTheProtocolVersion) {
  for (const Message& m : samples()) {
    const auto body = nlohmann::json::parse(encode(m).body);
    EXPECT_EQ(body.at("protocol"), kProtocolVersion);
  }
}

DecodeError::Kind kind_of(std::string_view type, std::string_view body) {
  try {
    decode(type, body);
  } catch (const DecodeError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "decoded: " << type << " " << body;
  return DecodeError::Kind::malformed;
}

TEST(ProtoCodec, AnotherProtocolVersionIsNamed) {
  try {
    decode("READY", R"({"protocol": 2, "anything": true})");
    FAIL();
  } catch (const DecodeError& e) {
    EXPECT_EQ(e.kind(), DecodeError::Kind::protocol_mismatch);
    EXPECT_EQ(e.peer_protocol(), 2);
  }
  // REFUSE is frozen: a worker of any version reads why it was refused.
  EXPECT_EQ(decode("REFUSE", R"({"protocol": 7, "reason": "why"})"), Message(Refuse{"why"}));
}

TEST(ProtoCodec, MalformedMessagesAreDecodeErrors) {
  using K = DecodeError::Kind;
  EXPECT_EQ(kind_of("NOPE", R"({"protocol": 1})"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", "not json"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", "[1]"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", "{}"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", R"({"protocol": "1"})"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", R"({"protocol": 1, "extra": 0})"), K::malformed);
  EXPECT_EQ(kind_of("REQUEST", R"({"protocol": 1})"), K::malformed);
  EXPECT_EQ(kind_of("REQUEST", R"({"protocol": 1, "credit": -1})"), K::malformed);
  EXPECT_EQ(kind_of("REQUEST", R"({"protocol": 1, "credit": 1.5})"), K::malformed);
  EXPECT_EQ(kind_of("READY", R"({"protocol": 1, "sim_version": 1, "host": "h",
                                 "worker": "w", "threads": 0})"),
            K::malformed);
  EXPECT_EQ(kind_of("ERROR", R"({"protocol": 1, "lease": {"job": -1, "token": 1},
                                 "error": "e"})"),
            K::malformed);
  EXPECT_EQ(kind_of("JOB", R"({"protocol": 1, "lease": {"job": 1, "token": 1}, "seed": 1,
                               "scenario": [], "series_every": 0})"),
            K::malformed);
  // A cost that overflows a double is not a finite number.
  std::string body = encode(samples()[2]).body;
  body.replace(body.find("\"cost\":") + 7, 18, "1e999");
  EXPECT_EQ(kind_of("RESULT", body), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", std::string(100000, '[')), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", std::string(kMaxBodyBytes + 1, ' ')), K::malformed);
  EXPECT_THROW(decode(std::vector<std::string>{"HEARTBEAT"}), DecodeError);
  EXPECT_THROW(decode(std::vector<std::string>{"HEARTBEAT", "{}", "{}"}), DecodeError);
}

// A cheap in-test fuzzer: mutated valid messages either decode or throw DecodeError.
TEST(ProtoCodec, MutatedMessagesNeverThrowAnythingElse) {
  std::mt19937_64 rng(12345);
  const char alphabet[] = "{}[]\",:0123456789.eE-+truefalsnl \\u00";
  int decoded = 0, refused = 0;
  for (const Message& m : samples()) {
    const Frames f = encode(m);
    for (int i = 0; i < 2000; ++i) {
      std::string body = f.body;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !body.empty(); ++e) {
        const size_t pos = rng() % body.size();
        switch (rng() % 3) {
          case 0:
            body[pos] = alphabet[rng() % (sizeof alphabet - 1)];
            break;
          case 1:
            body.erase(pos, 1 + rng() % 8);
            break;
          default:
            body.insert(pos, 1, alphabet[rng() % (sizeof alphabet - 1)]);
            break;
        }
      }
      try {
        decode(f.type, body);
        ++decoded;
      } catch (const DecodeError&) {
        ++refused;
      }
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(decoded, 0);
}

}  // namespace
}  // namespace swarmgrid::proto
