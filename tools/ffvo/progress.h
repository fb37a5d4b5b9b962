// Progress of long work (frames/s, ETA) on a terminal; silent when stderr is a pipe or a file,
// so logs and CI output stay clean. Also the log level shared by all commands and the
// SIGINT/SIGTERM flag that lets a long run stop between chunks without losing finished work.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace ffvo::cli {

enum class LogLevel { Quiet = 0, Info = 1, Debug = 2 };
void set_log_level(LogLevel l);
LogLevel log_level();
// printf-style messages to stderr, prefixed with "ffvo: "; info is shown unless --quiet.
void log_info(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void log_debug(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

class Progress {
 public:
  Progress(std::string label, int64_t total);
  ~Progress();  // ends the line it drew, if any
  void update(int64_t done);
  void finish();
  bool on_terminal() const { return tty_; }

 private:
  std::string label_;
  int64_t total_;
  bool tty_, drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

// Installs SIGINT and SIGTERM handlers that only set a flag (async-signal-safe). A second
// signal restores the default action, so a stuck run can still be killed with a second ^C.
void install_interrupt_handler();
bool interrupted();

}  // namespace ffvo::cli
