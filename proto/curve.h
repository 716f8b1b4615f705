#pragma once

// ZeroMQ CURVE keys for the service: key files written by
// `swarmgrid keygen` and allow-lists (proto/endpoint.h says which endpoints need them).
//
// Files: NAME.key holds the public key, NAME.key_secret the secret key (mode 0600), each as one
// 40-character z85 line. The public key is derived from the secret one, so a secret file is all
// a peer needs to load its own pair.

#include <set>
#include <string>

namespace swarmgrid::proto {

struct CurvePair {
  std::string public_key;  // z85, 40 characters
  std::string secret_key;  // z85, 40 characters (empty when only a public key is known)
};

// True when libzmq was built with CURVE.
bool curve_available();

// A fresh pair from zmq_curve_keypair. Throws std::runtime_error without CURVE.
CurvePair generate_curve_pair();

// Writes DIR/NAME.key (0644) and DIR/NAME.key_secret (0600); creates DIR. Throws
// std::invalid_argument with a sentence when a file exists or cannot be written.
void write_curve_pair(const std::string& dir, const std::string& name, const CurvePair& pair);

// Reads a secret key file and derives its public key. Throws std::invalid_argument with a
// sentence naming the file and what is wrong, also when the file says it holds a public key
// (keygen's "# ... public key" heading, or the name NAME.key).
CurvePair read_curve_secret(const std::string& path);

// Reads a public key file (one z85 key; blank lines and lines starting with # are skipped).
// Refuses a file that says it holds a secret key (heading, or the name NAME.key_secret).
std::string read_curve_public(const std::string& path);

// An allow-list: a directory (every *.key file in it) or one file with one z85 key per line.
std::set<std::string> read_allow_list(const std::string& path);

// True when `text` is a well-formed z85 CURVE key (40 characters that decode to 32 bytes).
bool valid_z85_key(const std::string& text);

}  // namespace swarmgrid::proto
