#include "progress.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdarg>
#include <cstdio>

namespace ffvo::cli {
namespace {
std::atomic<int> g_level{int(LogLevel::Info)};
volatile std::sig_atomic_t g_interrupted = 0;

void on_signal(int sig) {
  if (g_interrupted) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_interrupted = 1;
}

void vlog(const char* fmt, va_list ap) {
  std::fputs("ffvo: ", stderr);
  std::vfprintf(stderr, fmt, ap);
  std::fputc('\n', stderr);
}
}  // namespace

void set_log_level(LogLevel l) { g_level = int(l); }
LogLevel log_level() { return LogLevel(g_level.load()); }

void log_info(const char* fmt, ...) {
  if (g_level < int(LogLevel::Info)) return;
  va_list ap;
  va_start(ap, fmt);
  vlog(fmt, ap);
  va_end(ap);
}

void log_debug(const char* fmt, ...) {
  if (g_level < int(LogLevel::Debug)) return;
  va_list ap;
  va_start(ap, fmt);
  vlog(fmt, ap);
  va_end(ap);
}

Progress::Progress(std::string label, int64_t total)
    : label_(std::move(label)), total_(total),
      tty_(::isatty(STDERR_FILENO) && log_level() >= LogLevel::Info),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(int64_t done) {
  if (!tty_) return;
  auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  double s = std::chrono::duration<double>(now - start_).count();
  double rate = s > 0 ? double(done) / s : 0.0;
  double eta = rate > 0 ? double(total_ - done) / rate : 0.0;
  std::fprintf(stderr, "\r%s %lld/%lld  %.2f frames/s  ETA %02d:%02d  ", label_.c_str(), (long long)done,
               (long long)total_, rate, int(eta) / 60, int(eta) % 60);
  drawn_ = true;
}

void Progress::finish() {
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

void install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupted() { return g_interrupted != 0; }

}  // namespace ffvo::cli
