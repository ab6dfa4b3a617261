// Results: the JSON list of figures every luxpose-loadgen subcommand appends to, and
// how a subcommand fails. Not thread-safe.
#pragma once

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/status.h"

namespace luxpose::bench {

class Results {
 public:
  explicit Results(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_);
    if (in) {
      try {
        list_ = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception&) {
        list_ = nlohmann::json::array();
      }
    }
    if (!list_.is_array()) list_ = nlohmann::json::array();
  }
  void Add(const std::string& name, double value, const std::string& unit) {
    list_.push_back({{"name", name}, {"value", value}, {"unit", unit}});
    std::cout << "  " << name << " = " << value << " " << unit << "\n" << std::flush;
  }
  // `ratio` is value / baseline.
  void Add(const std::string& name, double value, const std::string& unit,
           double baseline) {
    list_.push_back({{"name", name},
                     {"value", value},
                     {"unit", unit},
                     {"baseline", baseline},
                     {"ratio", baseline != 0 ? value / baseline : 0}});
    std::cout << "  " << name << " = " << value << " " << unit << " (baseline "
              << baseline << ", ratio " << (baseline != 0 ? value / baseline : 0) << ")\n"
              << std::flush;
  }
  // The value of an earlier figure of this list (say, of the same run's baseline).
  std::optional<double> Value(const std::string& name) const {
    for (const auto& r : list_)
      if (r.value("name", "") == name && r.contains("value"))
        return r["value"].get<double>();
    return std::nullopt;
  }
  void Save() const {
    std::ofstream out(path_);
    out << list_.dump(2) << "\n";
  }

 private:
  std::string path_;
  nlohmann::json list_ = nlohmann::json::array();
};

inline int Fail(const Status& s) {
  std::cerr << "luxpose-loadgen: " << s.ToString() << "\n";
  return 1;
}

}  // namespace luxpose::bench
