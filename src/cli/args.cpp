#include "cli/args.h"

#include <charconv>
#include <cstring>

namespace iface::cli {

Args::Args(std::string verb, std::string synopsis, std::string description, std::vector<OptionSpec> options)
    : verb_(std::move(verb)), synopsis_(std::move(synopsis)), description_(std::move(description)),
      specs_(std::move(options)) {}

const OptionSpec* Args::find(const std::string& arg) const {
  for (const OptionSpec& s : specs_)
    if (arg == s.name || (!s.short_name.empty() && arg == s.short_name)) return &s;
  return nullptr;
}

bool Args::parse(int argc, char** argv) {
  bool only_positional = false;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (only_positional || a.size() < 2 || a[0] != '-') {
      positionals_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positional = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      help_ = true;
      printHelp(stdout);
      return true;
    }
    std::string value;
    bool has_inline_value = false;
    std::size_t eq = a.find('=');
    if (a.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
      has_inline_value = true;
    }
    const OptionSpec* s = find(a);
    if (!s) {
      usageError("unknown option '" + a + "'");
      return false;
    }
    if (s->takes_value) {
      if (!has_inline_value) {
        if (i + 1 >= argc) {
          usageError("option " + s->name + " needs a value (" + s->value_name + ")");
          return false;
        }
        value = argv[++i];
      }
    } else if (has_inline_value) {
      usageError("option " + s->name + " takes no value");
      return false;
    }
    auto& vals = values_[s->name];
    if (!vals.empty() && !s->repeatable) {
      usageError("option " + s->name + " given more than once");
      return false;
    }
    vals.push_back(value);
  }
  return true;
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() || it->second.empty() ? fallback : it->second.back();
}

const std::vector<std::string>& Args::all(const std::string& name) const {
  static const std::vector<std::string> kNone;
  auto it = values_.find(name);
  return it == values_.end() ? kNone : it->second;
}

void Args::printHelp(std::FILE* f) const {
  std::fprintf(f, "usage: iface %s %s\n\n%s\n", verb_.c_str(), synopsis_.c_str(), description_.c_str());
  if (specs_.empty()) return;
  std::fprintf(f, "\noptions:\n");
  for (const OptionSpec& s : specs_) {
    std::string left = "  ";
    if (!s.short_name.empty()) left += s.short_name + ", ";
    left += s.name;
    if (s.takes_value) left += " " + s.value_name;
    if (left.size() < 28) left.append(28 - left.size(), ' ');
    else left += "\n" + std::string(28, ' ');
    std::fprintf(f, "%s%s\n", left.c_str(), s.help.c_str());
  }
  std::fprintf(f, "  -h, --help                show this help\n");
}

int Args::usageError(const std::string& message) const {
  std::fprintf(stderr, "iface %s: %s\n(see 'iface %s --help')\n", verb_.c_str(), message.c_str(), verb_.c_str());
  return kExitUsage;
}

std::optional<long long> parseCount(const std::string& s) {
  long long v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < 0) return std::nullopt;
  return v;
}

std::optional<double> parseNumber(const std::string& s) {
  double v = 0;
  const char* b = s.data();
  if (!s.empty() && s[0] == '+') ++b;
  auto r = std::from_chars(b, s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace iface::cli
