#include "proto/curve.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <zmq.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace swarmgrid::proto {
namespace fs = std::filesystem;
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// The key lines of a file: trimmed, without blanks and # comments.
std::vector<std::string> key_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read the key file " + path + ".");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    lines.push_back(line);
  }
  return lines;
}

// Which half of a pair a key file holds, as far as it says: keygen heads each file with a
// comment naming it, and names the files NAME.key and NAME.key_secret. Any 32 bytes are a valid
// secret key, so the key itself cannot tell; a file that says it is the other half is refused at
// start instead of failing every handshake until the worker's patience runs out.
enum class KeyHalf { unknown, public_key, secret_key };

KeyHalf declared_half(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    line = trim(line);
    if (line.empty()) continue;
    if (line[0] != '#') break;
    if (line.find("secret key") != std::string::npos) return KeyHalf::secret_key;
    if (line.find("public key") != std::string::npos) return KeyHalf::public_key;
  }
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".key_secret") return KeyHalf::secret_key;
  if (ext == ".key") return KeyHalf::public_key;
  return KeyHalf::unknown;
}

std::string single_key(const std::string& path, const char* what) {
  const KeyHalf half = declared_half(path);
  if (std::string(what) == "secret" && half == KeyHalf::public_key) {
    throw std::invalid_argument("the file " + path +
                                " holds a public key, where a secret key is needed: pass this "
                                "peer's own NAME.key_secret.");
  }
  if (std::string(what) == "public" && half == KeyHalf::secret_key) {
    throw std::invalid_argument("the file " + path +
                                " holds a secret key, where a public key is needed: pass the "
                                "peer's NAME.key, and keep the secret one private.");
  }
  const std::vector<std::string> lines = key_lines(path);
  if (lines.size() != 1 || !valid_z85_key(lines[0])) {
    throw std::invalid_argument(std::string("the file ") + path + " does not hold one z85 " + what +
                                " key (40 characters, as written by swarmgrid keygen).");
  }
  return lines[0];
}

void write_text(const fs::path& path, const std::string& text, mode_t mode) {
  if (fs::exists(path)) {
    throw std::invalid_argument("the key file " + path.string() +
                                " already exists; remove it or choose another --out or --name.");
  }
  // Created with its final mode, so a secret is never readable by others, not even briefly.
  const mode_t old = ::umask(0);
  FILE* file = nullptr;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, mode);
  ::umask(old);
  if (fd >= 0) file = ::fdopen(fd, "w");
  if (!file || std::fputs(text.c_str(), file) < 0 || std::fclose(file) != 0) {
    throw std::invalid_argument("cannot write the key file " + path.string() + ".");
  }
}

}  // namespace

bool curve_available() {
  return zmq_has("curve") != 0;
}

bool valid_z85_key(const std::string& text) {
  if (text.size() != 40) return false;
  uint8_t bytes[32];
  return zmq_z85_decode(bytes, text.c_str()) != nullptr;
}

CurvePair generate_curve_pair() {
  char pub[41] = {}, sec[41] = {};
  if (!curve_available() || zmq_curve_keypair(pub, sec) != 0) {
    throw std::runtime_error("this libzmq was built without CURVE; install one with libsodium.");
  }
  return CurvePair{pub, sec};
}

void write_curve_pair(const std::string& dir, const std::string& name, const CurvePair& pair) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw std::invalid_argument("cannot create the key directory " + dir + ".");
  }
  const fs::path base = fs::path(dir) / name;
  write_text(base.string() + ".key_secret",
             "# swarmgrid CURVE secret key: keep it private\n" + pair.secret_key + "\n", 0600);
  write_text(base.string() + ".key", "# swarmgrid CURVE public key\n" + pair.public_key + "\n",
             0644);
}

CurvePair read_curve_secret(const std::string& path) {
  CurvePair pair;
  pair.secret_key = single_key(path, "secret");
  char pub[41] = {};
  if (zmq_curve_public(pub, pair.secret_key.c_str()) != 0) {
    throw std::invalid_argument("cannot derive a public key from " + path +
                                "; this libzmq may lack CURVE.");
  }
  pair.public_key = pub;
  return pair;
}

std::string read_curve_public(const std::string& path) {
  return single_key(path, "public");
}

std::set<std::string> read_allow_list(const std::string& path) {
  std::set<std::string> keys;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.path().extension() == ".key") keys.insert(read_curve_public(entry.path()));
    }
    if (keys.empty()) {
      throw std::invalid_argument("the allow-list directory " + path +
                                  " holds no public key files (*.key).");
    }
    return keys;
  }
  if (declared_half(path) == KeyHalf::secret_key) {
    throw std::invalid_argument("the allow-list " + path +
                                " holds a secret key; list the workers' public keys (NAME.key).");
  }
  for (const std::string& line : key_lines(path)) {
    if (!valid_z85_key(line)) {
      throw std::invalid_argument("the allow-list " + path +
                                  " has a line that is not a z85 key: \"" + line.substr(0, 60) +
                                  "\".");
    }
    keys.insert(line);
  }
  if (keys.empty()) throw std::invalid_argument("the allow-list " + path + " holds no keys.");
  return keys;
}

}  // namespace swarmgrid::proto
