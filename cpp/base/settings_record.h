// copac::SettingsRecord: a settings struct's fields as (name, value) pairs in their order, written
// once next to the struct's Validate (its Record() method) and read by whoever shows or stores the
// settings: the Python layer's as_dict, which the runners write into config.yaml.
//
// A dotted name ("model.lr") is a field of a nested struct. A float is kept as the decimal it was
// written as, to 7 significant digits (3e-4f is 0.0003, not 0.000300000014); a double as it is.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace copac {

class SettingsRecord {
 public:
  using Value = std::variant<bool, int64_t, uint64_t, double, std::string, std::vector<int>>;

  // The nearest double to the shortest decimal that reads back as `value` in 7 digits.
  static double Decimal(float value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.7g", value);
    return std::strtod(text, nullptr);
  }

  template <typename T>
  SettingsRecord& Add(const std::string& name, const T& value) {
    if constexpr (std::is_same_v<T, bool>) {
      fields_.emplace_back(name, Value(value));
    } else if constexpr (std::is_same_v<T, float>) {
      fields_.emplace_back(name, Value(Decimal(value)));
    } else if constexpr (std::is_floating_point_v<T>) {
      fields_.emplace_back(name, Value(static_cast<double>(value)));
    } else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) {
      fields_.emplace_back(name, Value(static_cast<uint64_t>(value)));
    } else if constexpr (std::is_integral_v<T>) {
      fields_.emplace_back(name, Value(static_cast<int64_t>(value)));
    } else {  // strings (and string literals), lists of ints
      fields_.emplace_back(
          name, Value(std::conditional_t<std::is_same_v<T, std::vector<int>>, std::vector<int>, std::string>(value)));
    }
    return *this;
  }

  // Every field of `nested`, each under "prefix.".
  SettingsRecord& Nest(const std::string& prefix, const SettingsRecord& nested) {
    for (const auto& [name, value] : nested.fields_) fields_.emplace_back(prefix + "." + name, value);
    return *this;
  }

  const std::vector<std::pair<std::string, Value>>& fields() const { return fields_; }

 private:
  std::vector<std::pair<std::string, Value>> fields_;
};

}  // namespace copac
