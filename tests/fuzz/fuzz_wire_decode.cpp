// libFuzzer target: the production wire decoder (proto/wire.cpp, proto/codec.cpp) on arbitrary
// frames. Input layout: frames separated by a 0x00 byte (a coordinator sees any number of
// frames after the identity). The decoder may only throw DecodeError; what it accepts must
// survive encode -> decode unchanged.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "proto/codec.h"
#include "proto/wire.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> frames;
  size_t start = 0;
  for (size_t i = 0; i <= input.size(); ++i) {
    if (i == input.size() || input[i] == '\0') {
      frames.push_back(input.substr(start, i - start));
      start = i + 1;
    }
  }
  swarmgrid::proto::Message message;
  try {
    message = swarmgrid::proto::decode(frames);
  } catch (const swarmgrid::proto::DecodeError&) {
    return 0;  // refused: the only allowed outcome for garbage
  }
  const swarmgrid::proto::Frames again = swarmgrid::proto::encode(message);
  const swarmgrid::proto::Message back = swarmgrid::proto::decode(again.type, again.body);
  if (!(back == message)) std::abort();  // accepted but does not round-trip
  return 0;
}
