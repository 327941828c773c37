// The metrics tools' tuning knobs: name=value arguments set options by name (feature_metrics, stroke_metrics).
#pragma once

#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <type_traits>

namespace tapeline::bench {

class Knobs {
 public:
  template <typename T>
  void add(const std::string& name, T* target) {
    m_set[name] = [target](const std::string& value) {
      if constexpr (std::is_same_v<T, double>)
        *target = std::stod(value);
      else if constexpr (std::is_same_v<T, bool>)
        *target = std::stoi(value) != 0;
      else
        *target = T(std::stoll(value));
    };
  }
  template <typename T>
  void add(const std::map<std::string, T*>& table) {
    for (const auto& [name, target] : table) add(name, target);
  }
  // Applies every name=value argument (others are left to the caller); false, after naming it on stderr, for
  // an unknown name.
  bool apply(int argc, char** argv) const {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto eq = a.find('=');
      if (eq == std::string::npos) continue;
      const auto it = m_set.find(a.substr(0, eq));
      if (it == m_set.end()) {
        std::fprintf(stderr, "unknown knob %s\n", a.c_str());
        return false;
      }
      it->second(a.substr(eq + 1));
    }
    return true;
  }

 private:
  std::map<std::string, std::function<void(const std::string&)>> m_set;
};

}  // namespace tapeline::bench
