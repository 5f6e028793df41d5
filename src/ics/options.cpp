#include "virial/ics/options.hpp"

#include <cmath>
#include <cstdlib>

#include "virial/core/errors.hpp"

namespace virial {

void SceneOptions::add(const std::string& name, const std::string& default_value, const std::string& help) {
  order_.push_back(name);
  options_[name] = {default_value, default_value, help};
}

void SceneOptions::parse(const std::vector<std::string>& args) {
  for (std::size_t k = 0; k < args.size(); ++k) {
    std::string arg = args[k];
    if (arg == "-o") arg = "--output";
    if (arg.rfind("--", 0) != 0) throw ConfigError("virial ics " + scene_ + ": unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else {
      if (k + 1 >= args.size()) throw ConfigError("virial ics " + scene_ + ": option --" + name + " needs a value");
      value = args[++k];
    }
    auto it = options_.find(name);
    if (it == options_.end())
      throw ConfigError("virial ics " + scene_ + ": unknown option --" + name + "; see virial ics " + scene_ + " --help");
    it->second.value = value;
  }
}

double SceneOptions::real(const std::string& name) const {
  const std::string& v = options_.at(name).value;
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x))
    throw ConfigError("virial ics " + scene_ + ": --" + name + " needs a number, got '" + v + "'");
  return x;
}

long long SceneOptions::integer(const std::string& name) const {
  double x = real(name);
  if (x != std::floor(x)) throw ConfigError("virial ics " + scene_ + ": --" + name + " needs a whole number");
  return static_cast<long long>(x);
}

std::string SceneOptions::text(const std::string& name) const { return options_.at(name).value; }

std::string SceneOptions::help() const {
  std::string out = "virial ics " + scene_ + " [options] -o FILE\n  " + summary_ + "\n\noptions:\n";
  for (const auto& name : order_) {
    const Option& o = options_.at(name);
    out += "  --" + name + std::string(name.size() < 18 ? 18 - name.size() : 1, ' ') + o.help +
           (o.default_value.empty() ? "" : " (default " + o.default_value + ")") + "\n";
  }
  return out;
}

}  // namespace virial
