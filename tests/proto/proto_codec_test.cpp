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
  result.lease = {42, kMaxExactInteger};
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
  return {Ready{1, "host", "host/1", 8, "0123456789abcdef"},
          Ready{1, "host", "host/1", 8, ""},
          Request{3},
          result,
          Error{Lease{1, 2}, "the scenario cannot be placed"},
          Error{std::nullopt, "RESULT has unknown field 'scenario'"},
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
  EXPECT_EQ(kProtocolVersion, 2);
  for (int version : {1, 3}) {
    try {
      decode("READY", R"({"protocol": )" + std::to_string(version) + R"(, "anything": true})");
      FAIL();
    } catch (const DecodeError& e) {
      EXPECT_EQ(e.kind(), DecodeError::Kind::protocol_mismatch);
      EXPECT_EQ(e.peer_protocol(), version);
    }
  }
  // REFUSE is frozen: a worker of any version reads why it was refused.
  EXPECT_EQ(decode("REFUSE", R"({"protocol": 7, "reason": "why"})"), Message(Refuse{"why"}));
}

TEST(ProtoCodec, MalformedMessagesAreDecodeErrors) {
  using K = DecodeError::Kind;
  EXPECT_EQ(kind_of("NOPE", R"({"protocol": 2})"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", "not json"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", "[1]"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", "{}"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", R"({"protocol": "1"})"), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", R"({"protocol": 2, "extra": 0})"), K::malformed);
  EXPECT_EQ(kind_of("REQUEST", R"({"protocol": 2})"), K::malformed);
  EXPECT_EQ(kind_of("REQUEST", R"({"protocol": 2, "credit": -1})"), K::malformed);
  EXPECT_EQ(kind_of("REQUEST", R"({"protocol": 2, "credit": 1.5})"), K::malformed);
  EXPECT_EQ(kind_of("READY", R"({"protocol": 2, "sim_version": 1, "host": "h",
                                 "worker": "w", "threads": 0})"),
            K::malformed);
  EXPECT_EQ(kind_of("ERROR", R"({"protocol": 2, "lease": {"job": -1, "token": 1},
                                 "error": "e"})"),
            K::malformed);
  EXPECT_EQ(kind_of("JOB", R"({"protocol": 2, "lease": {"job": 1, "token": 1}, "seed": 1,
                               "scenario": [], "series_every": 0})"),
            K::malformed);
  // A cost that overflows a double is not a finite number.
  std::string body = encode(samples()[3]).body;
  body.replace(body.find("\"cost\":") + 7, 18, "1e999");
  EXPECT_EQ(kind_of("RESULT", body), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", std::string(100000, '[')), K::malformed);
  EXPECT_EQ(kind_of("HEARTBEAT", std::string(kMaxBodyBytes + 1, ' ')), K::malformed);
  EXPECT_THROW(decode(std::vector<std::string>{"HEARTBEAT"}), DecodeError);
  EXPECT_THROW(decode(std::vector<std::string>{"HEARTBEAT", "{}", "{}"}), DecodeError);
}

// Version 2's lease tokens: 1 to 2^53 - 1, which every JSON decoder reads exactly (a double
// holds every integer up to 2^53). Version 1 drew them from all of uint64.
TEST(ProtoCodec, LeaseTokensStayBelowTwoToThe53) {
  const std::string max = std::to_string(kMaxExactInteger);
  EXPECT_EQ(max, "9007199254740991");
  const std::string ok =
      R"({"protocol": 2, "lease": {"job": 1, "token": )" + max + R"(}, "error": "e"})";
  EXPECT_EQ(decode("ERROR", ok), Message(Error{Lease{1, kMaxExactInteger}, "e"}));
  // A double reads the token back exactly: what JavaScript or jq would see.
  EXPECT_EQ(static_cast<int64_t>(static_cast<double>(kMaxExactInteger)), kMaxExactInteger);
  for (const char* token : {"9007199254740992", "18446744073709551615", "0", "-1", "1.5"}) {
    try {
      decode("ERROR", std::string(R"({"protocol": 2, "lease": {"job": 1, "token": )") + token +
                          R"(}, "error": "e"})");
      ADD_FAILURE() << token;
    } catch (const DecodeError& e) {
      EXPECT_NE(std::string(e.what()).find("field 'lease' field 'token'"), std::string::npos)
          << e.what();
    }
  }
}

std::string refusal(std::string_view type, std::string_view body) {
  try {
    decode(type, body);
  } catch (const DecodeError& e) {
    return e.what();
  }
  return "(decoded)";
}

// Every refusal names the field (or the type) at fault, as it was sent.
TEST(ProtoCodec, RefusalsNameTheFieldAndTheType) {
  EXPECT_EQ(refusal("FOO", "{}"), "unknown message type 'FOO'");
  EXPECT_EQ(refusal("\xff\n", "{}"), "unknown message type '\\xff\\x0a'");
  auto body = nlohmann::json::parse(encode(samples()[3]).body);
  body["scenario"] = nlohmann::json::object();
  EXPECT_EQ(refusal("RESULT", body.dump()), "RESULT has unknown field 'scenario'");
  body.erase("scenario");
  body["series"][1]["extra"] = 1;
  EXPECT_EQ(refusal("RESULT", body.dump()), "RESULT series row 1 has unknown field 'extra'");
  EXPECT_EQ(refusal("REQUEST", R"({"protocol": 2})"), "REQUEST lacks the field 'credit'");
  EXPECT_EQ(refusal("REQUEST", R"({"protocol": 2, "credit": "1"})"),
            "REQUEST field 'credit' is not an integer");
  EXPECT_EQ(refusal("READY", R"({"protocol": 2, "sim_version": 1, "host": "h", "worker": "w",
                                 "threads": 1, "instance": 5})"),
            "READY field 'instance' is not a string");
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
