#include "cli/flags.h"

#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace uavcr::cli {

void Flags::Define(const std::string& name, const std::string& default_value,
                   const std::string& help) {
  if (entries_.count(name) == 0) order_.push_back(name);
  entries_[name] = Entry{default_value, default_value, help, false, false};
}

void Flags::DefineSwitch(const std::string& name, const std::string& help) {
  if (entries_.count(name) == 0) order_.push_back(name);
  entries_[name] = Entry{"false", "false", help, true, false};
}

absl::Status Flags::Parse(int argc, const char* const* argv, int first,
                          std::vector<std::string>* positional) {
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      return absl::OkStatus();
    }
    if (arg.rfind("--", 0) != 0) {
      if (positional != nullptr) {
        positional->push_back(arg);
        continue;
      }
      return absl::InvalidArgumentError(absl::StrCat("unexpected argument \"", arg, "\""));
    }
    std::string name = arg.substr(2);
    std::string value;
    bool has_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      return absl::InvalidArgumentError(absl::StrCat("unknown flag --", name));
    }
    if (it->second.is_switch) {
      if (!has_value) value = "true";
      if (value != "true" && value != "false" && value != "1" && value != "0") {
        return absl::InvalidArgumentError(
            absl::StrCat("--", name, "=", value, " is not a boolean"));
      }
      value = (value == "true" || value == "1") ? "true" : "false";
    } else if (!has_value) {
      if (i + 1 >= argc) {
        return absl::InvalidArgumentError(absl::StrCat("flag --", name, " needs a value"));
      }
      value = argv[++i];
    }
    it->second.value = value;
    it->second.set = true;
  }
  return absl::OkStatus();
}

bool Flags::IsSet(const std::string& name) const {
  auto it = entries_.find(name);
  return it != entries_.end() && it->second.set;
}

std::string Flags::Str(const std::string& name) const {
  auto it = entries_.find(name);
  return it == entries_.end() ? std::string() : it->second.value;
}

absl::Status Flags::Int(const std::string& name, long long* out) const {
  const std::string v = Str(name);
  errno = 0;
  char* end = nullptr;
  long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || errno != 0 || *end != '\0') {
    return absl::InvalidArgumentError(absl::StrCat("--", name, "=", v, " is not an integer"));
  }
  *out = x;
  return absl::OkStatus();
}

absl::Status Flags::Double(const std::string& name, double* out) const {
  const std::string v = Str(name);
  errno = 0;
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || errno != 0 || *end != '\0') {
    return absl::InvalidArgumentError(absl::StrCat("--", name, "=", v, " is not a number"));
  }
  *out = x;
  return absl::OkStatus();
}

absl::Status Flags::Bool(const std::string& name, bool* out) const {
  const std::string v = Str(name);
  if (v == "1" || v == "true" || v == "yes") {
    *out = true;
  } else if (v == "0" || v == "false" || v == "no") {
    *out = false;
  } else {
    return absl::InvalidArgumentError(absl::StrCat("--", name, "=", v, " is not a boolean"));
  }
  return absl::OkStatus();
}

bool Flags::Switch(const std::string& name) const { return Str(name) == "true"; }

std::string Flags::Help() const {
  std::ostringstream os;
  for (const auto& name : order_) {
    const Entry& e = entries_.at(name);
    os << "  --" << name;
    if (!e.is_switch) {
      os << " (default: " << (e.default_value.empty() ? "\"\"" : e.default_value) << ")";
    }
    os << "\n      " << e.help << "\n";
  }
  return os.str();
}

}  // namespace uavcr::cli
