// Command-line options of an IC scene: `--name value` pairs with defaults and help.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace virial {

class SceneOptions {
 public:
  SceneOptions(std::string scene, std::string summary) : scene_(std::move(scene)), summary_(std::move(summary)) {}
  void add(const std::string& name, const std::string& default_value, const std::string& help);
  // Parses the arguments; throws ConfigError for an unknown option or a missing value.
  void parse(const std::vector<std::string>& args);
  double real(const std::string& name) const;
  long long integer(const std::string& name) const;
  std::string text(const std::string& name) const;
  std::string help() const;
  const std::string& summary() const { return summary_; }

 private:
  struct Option {
    std::string value, default_value, help;
  };
  std::string scene_, summary_;
  std::vector<std::string> order_;
  std::map<std::string, Option> options_;
};

}  // namespace virial
