#pragma once
// Internal to io: strict reading of YAML maps, shared by the config and scene loaders.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io::internal {

// A YAML file of at most 1 MiB (a scene or a config is a few hundred bytes; 50 MB took 46 s
// and 4.9 GB before it was refused), and only a regular file.
constexpr uint64_t kMaxYamlBytes = uint64_t{1} << 20;
inline YAML::Node LoadYamlFile(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path, kMaxYamlBytes);
  try {
    return YAML::Load(std::string(bytes.begin(), bytes.end()));
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": not valid YAML: " + e.what());
  }
}

// A map node whose keys are all among `allowed`; `where` names it in messages.
class Section {
 public:
  Section(std::string file, std::string where, const YAML::Node& node,
          std::set<std::string> allowed)
      : file_(std::move(file)), where_(std::move(where)), node_(node) {
    if (!node_.IsMap()) {
      throw InputError(file_ + ": " + (where_.empty() ? "the top level" : "'" + where_ + "'") +
                       " must be a map of keys");
    }
    for (const auto& entry : node_) {
      if (!entry.first.IsScalar()) {
        throw InputError(file_ + ": " + (where_.empty() ? "top-level" : "'" + where_ + "'") +
                         " keys must be plain names");
      }
      const std::string key = entry.first.Scalar();
      if (allowed.count(key) == 0) {
        throw InputError(file_ + ": unknown key '" + Name(key) + "'");
      }
    }
  }

  bool Has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  std::string Name(const std::string& key) const {
    return where_.empty() ? key : where_ + "." + key;
  }
  const YAML::Node Child(const std::string& key) const { return node_[key]; }

  // Every number read is finite: YAML's .nan and .inf are refused by name.
  template <typename T>
  T Get(const std::string& key) const {
    if (!Has(key)) throw InputError(file_ + ": missing key '" + Name(key) + "'");
    T value;
    try {
      value = node_[key].as<T>();
    } catch (const YAML::Exception&) {
      throw InputError(file_ + ": key '" + Name(key) + "' has a value of the wrong type");
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) {
        throw InputError(file_ + ": key '" + Name(key) + "' must be a finite number");
      }
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double v : value) {
        if (!std::isfinite(v)) {
          throw InputError(file_ + ": key '" + Name(key) + "' must hold finite numbers");
        }
      }
    }
    return value;
  }
  // A finite number within [lower, upper], named with its unit's range when it is not.
  double Within(const std::string& key, double lower, double upper) const {
    const double value = Get<double>(key);
    if (!(value >= lower && value <= upper)) {
      throw InputError(file_ + ": key '" + Name(key) + "' must be in [" + Number(lower) + ", " +
                       Number(upper) + "], not " + Number(value));
    }
    return value;
  }
  template <typename T>
  void Read(const std::string& key, T* value) const {
    if (Has(key)) *value = Get<T>(key);
  }
  double Positive(const std::string& key) const {
    const double value = Get<double>(key);
    if (!(std::isfinite(value) && value > 0.0)) {
      throw InputError(file_ + ": key '" + Name(key) + "' must be positive and finite");
    }
    return value;
  }

  const std::string& file() const { return file_; }
  static std::string Number(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

 private:
  std::string file_, where_;
  YAML::Node node_;
};

}  // namespace planegrip::io::internal
