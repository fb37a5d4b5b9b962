#include "args.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "ffvo/runtime/error.h"

namespace ffvo::cli {

Args& Args::flag(const std::string& name, const std::string& help) {
  opts_[name] = Opt{true, "", help, ""};
  order_.push_back(name);
  return *this;
}

Args& Args::option(const std::string& name, const std::string& def, const std::string& help) {
  opts_[name] = Opt{false, def, help, def};
  order_.push_back(name);
  return *this;
}

std::string Args::help_text() const {
  std::string s = usage_ + "\n\noptions:\n";
  for (const auto& n : order_) {
    const Opt& o = opts_.at(n);
    std::string left = "  --" + n + (o.is_flag ? "" : " V");
    if (left.size() < 24) left.resize(24, ' ');
    s += left + " " + o.help;
    if (!o.is_flag && !o.def.empty()) s += " (default " + o.def + ")";
    s += "\n";
  }
  s += "  --help                 this text\n";
  return s;
}

bool Args::parse(int argc, char** argv, int* exit_code) {
  for (int k = 1; k < argc; ++k) {
    std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::fputs(help_text().c_str(), stdout);
      *exit_code = 0;
      return false;
    }
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string name = a.substr(2), value;
      bool inline_value = false;
      size_t eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      auto it = opts_.find(name);
      if (it == opts_.end()) {
        std::fprintf(stderr, "error: unknown option --%s (see --help)\n", name.c_str());
        *exit_code = 2;
        return false;
      }
      Opt& o = it->second;
      o.given = true;
      if (o.is_flag) {
        if (inline_value) {
          std::fprintf(stderr, "error: --%s takes no value\n", name.c_str());
          *exit_code = 2;
          return false;
        }
        continue;
      }
      if (!inline_value) {
        if (k + 1 >= argc) {
          std::fprintf(stderr, "error: --%s needs a value\n", name.c_str());
          *exit_code = 2;
          return false;
        }
        value = argv[++k];
      }
      o.value = value;
      continue;
    }
    pos_.push_back(a);
  }
  return true;
}

bool Args::has(const std::string& name) const {
  auto it = opts_.find(name);
  return it != opts_.end() && it->second.given;
}

std::string Args::str(const std::string& name) const {
  auto it = opts_.find(name);
  if (it == opts_.end()) throw Error("internal: option --" + name + " was not declared");
  return it->second.value;
}

int Args::i(const std::string& name) const {
  std::string v = str(name);
  char* end = nullptr;
  errno = 0;
  long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end || errno) throw Error("--" + name + ": '" + v + "' is not an integer");
  return int(x);
}

double Args::f(const std::string& name) const {
  std::string v = str(name);
  char* end = nullptr;
  errno = 0;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || errno) throw Error("--" + name + ": '" + v + "' is not a number");
  return x;
}

}  // namespace ffvo::cli
