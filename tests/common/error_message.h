// The message of the ffvo::Error a call throws, for tests of bad input: "no error" when it
// throws none (so a missing error shows up in the assertion's output).
#pragma once
#include <functional>
#include <string>

#include "ffvo/runtime/error.h"

inline std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const ffvo::Error& e) {
    return e.what();
  }
  return "no error";
}
