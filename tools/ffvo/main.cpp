// ffvo: monocular driving video -> camera poses and a global 3-D map.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "command.h"
#include "ffvo/runtime/error.h"

namespace ffvo::cli {

std::vector<Command>& command_table() {
  static std::vector<Command> t;
  return t;
}

namespace {
void print_usage(FILE* out) {
  auto cmds = command_table();
  std::sort(cmds.begin(), cmds.end(), [](const Command& a, const Command& b) {
    return std::strcmp(a.name, b.name) < 0;
  });
  std::fprintf(out,
               "ffvo %s - monocular driving video to camera poses and a 3-D map\n\n"
               "usage: ffvo <command> [options]    (ffvo <command> --help for its options)\n\n"
               "commands:\n",
               FFVO_VERSION);
  for (const auto& c : cmds) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
}
}  // namespace

}  // namespace ffvo::cli

int main(int argc, char** argv) {
  using namespace ffvo::cli;
  if (argc < 2) {
    print_usage(stderr);
    return kExitUsage;
  }
  std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return kExitOk;
  }
  if (name == "--version") {
    std::printf("ffvo %s\n", FFVO_VERSION);
    return kExitOk;
  }
  for (const auto& c : command_table()) {
    if (name == c.name) {
      try {
        return c.fn(argc - 1, argv + 1);
      } catch (const ffvo::Error& e) {
        std::fprintf(stderr, "ffvo %s: error: %s\n", c.name, e.what());
        return kExitFailure;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "ffvo %s: internal error: %s\n", c.name, e.what());
        return kExitFailure;
      }
    }
  }
  std::fprintf(stderr, "ffvo: unknown command '%s'\n\n", name.c_str());
  print_usage(stderr);
  return kExitUsage;
}
