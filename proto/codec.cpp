#include "proto/codec.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <type_traits>

namespace swarmgrid::proto {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& what) {
  throw DecodeError(DecodeError::Kind::malformed, what);
}

// --- encoding ---------------------------------------------------------------------------------

json lease_json(const Lease& lease) {
  return json{{"job", lease.job}, {"token", lease.token}};
}

struct Encoder {
  json& body;
  void operator()(const Ready& m) {
    body["sim_version"] = m.sim_version;
    body["host"] = m.host;
    body["worker"] = m.worker;
    body["threads"] = m.threads;
    if (!m.instance.empty()) body["instance"] = m.instance;
  }
  void operator()(const Request& m) { body["credit"] = m.credit; }
  void operator()(const Result& m) {
    body["lease"] = lease_json(m.lease);
    body["seed"] = m.seed;
    body["sim_version"] = m.sim_version;
    body["cost"] = m.cost;
    body["d"] = m.d;
    body["u"] = m.u;
    body["pc"] = m.pc;
    body["d_groups"] = m.d_groups;
    body["u_groups"] = m.u_groups;
    body["pc_groups"] = m.pc_groups;
    body["steps"] = m.steps;
    json series = json::array();
    for (const SeriesRow& row : m.series) {
      series.push_back(json{
          {"t", row.t}, {"d", row.d}, {"u", row.u}, {"pc", row.pc}, {"pc_groups", row.pc_groups}});
    }
    body["series"] = std::move(series);
    body["wall_seconds"] = m.wall_seconds;
  }
  void operator()(const Error& m) {
    if (m.lease) body["lease"] = lease_json(*m.lease);
    body["error"] = m.error.substr(0, kMaxStringBytes);
  }
  void operator()(const Heartbeat&) {}
  void operator()(const Bye& m) {
    json returned = json::array();
    for (const Lease& lease : m.returned) returned.push_back(lease_json(lease));
    body["returned"] = std::move(returned);
  }
  void operator()(const Welcome& m) {
    body["search"] = m.search;
    body["heartbeat_ms"] = m.heartbeat_ms;
  }
  void operator()(const Refuse& m) { body["reason"] = m.reason.substr(0, kMaxStringBytes); }
  void operator()(const Job& m) {
    body["lease"] = lease_json(m.lease);
    body["seed"] = m.seed;
    body["scenario"] = m.scenario;
    body["series_every"] = m.series_every;
  }
  void operator()(const Reconnect& m) { body["reason"] = m.reason; }
  void operator()(const Done& m) { body["reason"] = m.reason; }
};

// The type frame of each message, in the order of the Message variant (messages.h): the one
// list of message types.
constexpr const char* kTypeNames[] = {"READY",     "REQUEST",   "RESULT",  "ERROR",
                                      "HEARTBEAT", "BYE",       "WELCOME", "REFUSE",
                                      "JOB",       "RECONNECT", "DONE"};
static_assert(std::size(kTypeNames) == std::variant_size_v<Message>);

template <typename T, size_t I = 0>
constexpr size_t index_in_message() {
  if constexpr (std::is_same_v<std::variant_alternative_t<I, Message>, T>) {
    return I;
  } else {
    return index_in_message<T, I + 1>();
  }
}

// "READY" for Ready, and so on.
template <typename T>
constexpr const char* name_of() {
  return kTypeNames[index_in_message<T>()];
}

// --- decoding ---------------------------------------------------------------------------------

// Rejects bodies nested deeper than kMaxJsonDepth before the parser (and later the json
// destructor) ever recurse on them.
void check_depth(std::string_view body) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (char c : body) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) fail("the message body is nested too deeply");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

// A type frame as it may appear in a log line: printable ASCII, at most 32 characters.
std::string printable(std::string_view text) {
  std::string out;
  for (char c : text.substr(0, 32)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f && c != '\'' && c != '\\') {
      out += c;
    } else {
      static const char* digits = "0123456789abcdef";
      out += "\\x";
      out += digits[u >> 4];
      out += digits[u & 15];
    }
  }
  if (text.size() > 32) out += "...";
  return out;
}

// Reads the fields of one JSON object, each exactly once, and refuses keys it did not read.
// Every refusal names the message (or the part of it) and the field.
class Reader {
 public:
  Reader(const json& object, std::string where) : object_(object), where_(std::move(where)) {
    if (!object_.is_object()) fail(where_ + " is not a JSON object");
  }

  const json& at(const char* key) {
    auto it = object_.find(key);
    if (it == object_.end()) fail(where_ + " lacks the field '" + key + "'");
    read_.emplace_back(key);
    return *it;
  }

  bool has(const char* key) const { return object_.contains(key); }

  int64_t integer(const char* key, int64_t lo, int64_t hi) {
    const json& v = at(key);
    int64_t x = 0;
    if (v.is_number_unsigned()) {
      const uint64_t u = v.get<uint64_t>();
      if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) out_of_range(key);
      x = static_cast<int64_t>(u);
    } else if (v.is_number_integer()) {
      x = v.get<int64_t>();
    } else {
      fail(where_ + " field '" + key + "' is not an integer");
    }
    if (x < lo || x > hi) out_of_range(key);
    return x;
  }

  int small(const char* key, int lo, int hi) { return static_cast<int>(integer(key, lo, hi)); }

  uint64_t unsigned64(const char* key) {
    const json& v = at(key);
    if (v.is_number_unsigned()) return v.get<uint64_t>();
    if (v.is_number_integer() && v.get<int64_t>() >= 0)
      return static_cast<uint64_t>(v.get<int64_t>());
    fail(where_ + " field '" + key + "' is not a non-negative integer");
  }

  double number(const char* key) { return finite(at(key), key); }

  std::vector<double> numbers(const char* key, size_t max_size) {
    const json& v = at(key);
    if (!v.is_array()) fail(where_ + " field '" + key + "' is not an array");
    if (v.size() > max_size) out_of_range(key);
    std::vector<double> out;
    out.reserve(v.size());
    for (const json& x : v) out.push_back(finite(x, key));
    return out;
  }

  std::string string(const char* key) {
    const json& v = at(key);
    if (!v.is_string()) fail(where_ + " field '" + key + "' is not a string");
    const auto& s = v.get_ref<const std::string&>();
    if (s.size() > kMaxStringBytes) out_of_range(key);
    return s;
  }

  Lease lease(const char* key) {
    Reader r(at(key), where_ + " field '" + key + "'");
    Lease lease{r.integer("job", 0, kMaxExactInteger), r.integer("token", 1, kMaxExactInteger)};
    r.finish();
    return lease;
  }

  // Every key present must have been read: unknown fields are refused, by name.
  void finish() const {
    if (read_.size() == object_.size()) return;
    for (const auto& [key, value] : object_.items()) {
      if (std::find(read_.begin(), read_.end(), key) == read_.end()) {
        fail(where_ + " has unknown field '" + printable(key) + "'");
      }
    }
  }

 private:
  [[noreturn]] void out_of_range(const char* key) {
    fail(where_ + " field '" + key + "' is out of range");
  }
  double finite(const json& v, const char* key) {
    if (!v.is_number()) fail(where_ + " field '" + key + "' is not a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(where_ + " field '" + key + "' is not finite");
    return x;
  }

  const json& object_;
  std::string where_;
  std::vector<std::string> read_;
};

Result decode_result(Reader& r) {
  Result m;
  m.lease = r.lease("lease");
  m.seed = r.unsigned64("seed");
  m.sim_version = r.small("sim_version", 0, std::numeric_limits<int>::max());
  m.cost = r.number("cost");
  m.d = r.number("d");
  m.u = r.number("u");
  m.pc = r.number("pc");
  m.d_groups = r.numbers("d_groups", kMaxGroups);
  m.u_groups = r.numbers("u_groups", kMaxGroups);
  m.pc_groups = r.numbers("pc_groups", kMaxGroups);
  m.steps = r.integer("steps", 0, kMaxExactInteger);
  const json& series = r.at("series");
  if (!series.is_array()) fail("RESULT field 'series' is not an array");
  if (series.size() > kMaxSeriesRows) fail("RESULT field 'series' is out of range");
  for (size_t i = 0; i < series.size(); ++i) {
    Reader sr(series[i], "RESULT series row " + std::to_string(i));
    SeriesRow row;
    row.t = sr.number("t");
    row.d = sr.number("d");
    row.u = sr.number("u");
    row.pc = sr.number("pc");
    row.pc_groups = sr.numbers("pc_groups", kMaxGroups);
    sr.finish();
    m.series.push_back(std::move(row));
  }
  m.wall_seconds = r.number("wall_seconds");
  return m;
}

Bye decode_bye(Reader& r) {
  const json& returned = r.at("returned");
  if (!returned.is_array()) fail("BYE field 'returned' is not an array");
  if (returned.size() > kMaxReturned) fail("BYE field 'returned' is out of range");
  Bye m;
  for (size_t i = 0; i < returned.size(); ++i) {
    Reader lr(returned[i], "BYE lease " + std::to_string(i));
    m.returned.push_back(
        Lease{lr.integer("job", 0, kMaxExactInteger), lr.integer("token", 1, kMaxExactInteger)});
    lr.finish();
  }
  return m;
}

Message decode_body(std::string_view type, Reader& r) {
  if (type == name_of<Ready>()) {
    Ready m;
    m.sim_version = r.small("sim_version", 0, std::numeric_limits<int>::max());
    m.host = r.string("host");
    m.worker = r.string("worker");
    m.threads = r.small("threads", 1, kMaxThreads);
    if (r.has("instance")) m.instance = r.string("instance");
    return m;
  }
  if (type == name_of<Request>()) return Request{r.small("credit", 0, kMaxThreads)};
  if (type == name_of<Result>()) return decode_result(r);
  if (type == name_of<Error>()) {
    Error m;
    if (r.has("lease")) m.lease = r.lease("lease");
    m.error = r.string("error");
    return m;
  }
  if (type == name_of<Heartbeat>()) return Heartbeat{};
  if (type == name_of<Bye>()) return decode_bye(r);
  if (type == name_of<Welcome>()) {
    Welcome m;
    m.search = r.string("search");
    m.heartbeat_ms = r.integer("heartbeat_ms", 1, 3'600'000);
    return m;
  }
  if (type == name_of<Refuse>()) return Refuse{r.string("reason")};
  if (type == name_of<Job>()) {
    Job m;
    m.lease = r.lease("lease");
    m.seed = r.unsigned64("seed");
    const json& scenario = r.at("scenario");
    if (!scenario.is_object()) fail("JOB field 'scenario' is not an object");
    m.scenario = scenario;
    m.series_every = r.number("series_every");
    if (m.series_every < 0) fail("JOB field 'series_every' is out of range");
    return m;
  }
  if (type == name_of<Reconnect>()) return Reconnect{r.string("reason")};
  if (type == name_of<Done>()) return Done{r.string("reason")};
  fail("unknown message type '" + printable(type) + "'");
}

bool known_type(std::string_view type) {
  return std::find(std::begin(kTypeNames), std::end(kTypeNames), type) != std::end(kTypeNames);
}

}  // namespace

const char* type_name(const Message& message) {
  return kTypeNames[message.index()];
}

Frames encode(const Message& message, int protocol) {
  json body = json::object();
  body["protocol"] = protocol;
  std::visit(Encoder{body}, message);
  // Strings from the system (host names, error texts) may hold invalid UTF-8: replace it
  // rather than throw.
  return Frames{type_name(message), body.dump(-1, ' ', false, json::error_handler_t::replace)};
}

Message decode(std::string_view type, std::string_view body) {
  if (!known_type(type)) fail("unknown message type '" + printable(type) + "'");
  if (body.size() > kMaxBodyBytes) fail("the message body is too large");
  check_depth(body);
  const json parsed = json::parse(body.begin(), body.end(), nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded()) fail(std::string(type) + " body is not valid JSON");
  Reader r(parsed, std::string(type));
  const json& protocol = r.at("protocol");
  if (!protocol.is_number_integer())
    fail(std::string(type) + " field 'protocol' is not an integer");
  const int64_t version = protocol.is_number_unsigned()
                              ? static_cast<int64_t>(std::min<uint64_t>(
                                    protocol.get<uint64_t>(), std::numeric_limits<int>::max()))
                              : protocol.get<int64_t>();
  if (version != kProtocolVersion && type != "REFUSE") {
    const int peer = static_cast<int>(std::clamp<int64_t>(version, std::numeric_limits<int>::min(),
                                                          std::numeric_limits<int>::max()));
    throw DecodeError(DecodeError::Kind::protocol_mismatch,
                      "peer speaks protocol version " + std::to_string(peer) + ", this is " +
                          std::to_string(kProtocolVersion),
                      peer);
  }
  Message m = decode_body(type, r);
  r.finish();
  return m;
}

}  // namespace swarmgrid::proto
