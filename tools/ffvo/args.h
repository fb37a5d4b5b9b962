// A small flag parser shared by all subcommands: --name value, --name=value, boolean --flag,
// positionals. Unknown flags are an error (exit code 2) that names the flag.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace ffvo::cli {

class Args {
 public:
  // `usage` is printed for --help; each option is declared before parse().
  explicit Args(std::string usage) : usage_(std::move(usage)) {}
  Args& flag(const std::string& name, const std::string& help);                 // boolean
  Args& option(const std::string& name, const std::string& def, const std::string& help);

  // Returns false when the caller should exit: *exit_code is 0 after --help, 2 on a bad flag.
  bool parse(int argc, char** argv, int* exit_code);

  bool has(const std::string& name) const;   // flag given, or option given explicitly
  std::string str(const std::string& name) const;
  int i(const std::string& name) const;      // throws ffvo::Error on a non-integer
  double f(const std::string& name) const;   // throws ffvo::Error on a non-number
  const std::vector<std::string>& positional() const { return pos_; }
  std::string help_text() const;

 private:
  struct Opt { bool is_flag; std::string def, help, value; bool given = false; };
  std::string usage_;
  std::map<std::string, Opt> opts_;
  std::vector<std::string> order_;
  std::vector<std::string> pos_;
};

}  // namespace ffvo::cli
