// Subcommands of the `ffvo` binary register themselves from their own files:
//   FFVO_COMMAND(render, "cloud and trajectories -> PNG", cmd_render);
// so adding a command never edits a shared table. Each returns the process exit code.
#pragma once
#include <string>
#include <vector>

namespace ffvo::cli {

using CommandFn = int (*)(int argc, char** argv);  // argv[0] is the subcommand name

struct Command {
  const char* name;
  const char* summary;
  CommandFn fn;
};

std::vector<Command>& command_table();

struct CommandRegistrar {
  CommandRegistrar(const char* name, const char* summary, CommandFn fn) {
    command_table().push_back({name, summary, fn});
  }
};

// Exit codes shared by all commands.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // the work failed (bad input file, I/O error, ...)
constexpr int kExitUsage = 2;     // bad flags or arguments
constexpr int kExitInterrupted = 130;

}  // namespace ffvo::cli

#define FFVO_COMMAND(name, summary, fn) \
  static ::ffvo::cli::CommandRegistrar ffvo_cmd_registrar_##name(#name, summary, fn)
