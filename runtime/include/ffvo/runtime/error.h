// Errors that reach a user: every message names the file (or tensor) and the problem.
#pragma once
#include <stdexcept>
#include <string>

namespace ffvo {

// Thrown for bad input (files, flags, shapes). Callers at the CLI boundary print what() and exit
// with a non-zero code; nothing inside the library aborts on bad input.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& msg) : std::runtime_error(msg) {}
};

// "path: problem" - the one format for file-related errors.
inline Error file_error(const std::string& path, const std::string& problem) {
  return Error(path + ": " + problem);
}

}  // namespace ffvo
