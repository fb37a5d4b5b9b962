// libFuzzer target: ffvo::Json::parse gives a value or an ffvo::Error; a parsed value
// serializes and parses back to itself.
#include <cstdlib>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ffvo::Json j;
  try {
    j = ffvo::Json::parse(reinterpret_cast<const char*>(data), size, "fuzz");
  } catch (const ffvo::Error&) {
    return 0;
  }
  for (int indent : {-1, 2}) {
    std::string s;
    try {
      s = j.dump(indent);
    } catch (const ffvo::Error&) {
      return 0;  // non-finite numbers cannot be written
    }
    if (ffvo::Json::parse(s, "fuzz round trip") != j) std::abort();
  }
  return 0;
}
