// The one way a settings struct reports a bad field (docs/design.md, "Settings structs"):
//
//   const FieldCheck check("GradientSearchSettings");
//   check.Require(screen >= 1, "screen", ">= 1", screen);
//
// throws std::invalid_argument("GradientSearchSettings.screen should be >= 1, got 0"): the owner,
// the field, the bound and the value, always. Header-only and standard-library-only, so every
// layer (cpp/safety included) can use it.
#pragma once

#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace copac {

class FieldCheck {
 public:
  explicit FieldCheck(std::string owner) : owner_(std::move(owner)) {}

  template <class T>
  void Require(bool ok, const std::string& field, const std::string& bound, const T& value) const {
    if (!ok) Fail(field, bound, Format(value));
  }

  // Hidden layer widths: at least one, each >= 1 (the networks' own bounds come later, in MlpSettings).
  void RequireWidths(const std::string& field, const std::vector<int>& widths) const {
    Require(!widths.empty(), field, "at least one layer width", "none");
    for (int w : widths) Require(w >= 1, field, "positive widths", w);
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& bound, const std::string& got) const {
    throw std::invalid_argument(owner_ + "." + field + " should be " + bound + ", got " + got);
  }

  // Numbers with ten significant digits (1e-09 stays 1e-09, 0.1 stays 0.1); strings as they are.
  template <class T>
  static std::string Format(const T& value) {
    if constexpr (std::is_convertible_v<T, std::string>) {
      return std::string(value);
    } else {
      std::ostringstream out;
      if constexpr (std::is_same_v<T, bool>) {
        out << (value ? "true" : "false");
      } else {
        out << std::setprecision(10) << value;
      }
      return out.str();
    }
  }

 private:
  std::string owner_;
};

}  // namespace copac
