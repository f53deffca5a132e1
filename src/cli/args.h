// A small command-line parser shared by the verbs: flags, options with values, positionals.
#pragma once

#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace iface::cli {

// Exit codes shared by all verbs.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;  // invalid input, or the work failed
inline constexpr int kExitUsage = 2;  // bad command line

struct OptionSpec {
  std::string name;       // "--root"
  std::string short_name; // "-o" (may be empty)
  bool takes_value = false;
  bool repeatable = false;
  std::string value_name; // "DIR"
  std::string help;
};

class Args {
 public:
  Args(std::string verb, std::string synopsis, std::string description, std::vector<OptionSpec> options);

  // Parses argv (after the verb). Returns false on a usage error (message printed to stderr).
  // --help prints the help and sets helpRequested().
  bool parse(int argc, char** argv);
  bool helpRequested() const { return help_; }

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  const std::vector<std::string>& all(const std::string& name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

  void printHelp(std::FILE* f) const;
  int usageError(const std::string& message) const;  // prints and returns kExitUsage

 private:
  const OptionSpec* find(const std::string& arg) const;
  std::string verb_, synopsis_, description_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positionals_;
  bool help_ = false;
};

// Parses a non-negative integer option value; returns nullopt when malformed.
std::optional<long long> parseCount(const std::string& s);
std::optional<double> parseNumber(const std::string& s);

}  // namespace iface::cli
