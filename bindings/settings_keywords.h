// A settings struct's Python face, made from one list of its fields:
//
//   SettingsKeywords<rl::SacSettings>("SacSettings")
//       .Field("hidden", &rl::SacSettings::hidden)
//       .Field("model_lr", &MbpoSettings::model, &MbpoModelSettings::lr)  // a nested field
//       .Def(cls);
//
// SacSettings(hidden=[64, 64]) then starts from a default-constructed struct, so each keyword's
// default is the C++ one (there is no second copy of it here), sets what it is given and validates
// the struct. An unknown keyword, a positional argument or a value of the wrong type is a TypeError
// that names it; the docstring lists every keyword with its default. Each Field is also a read-only
// attribute of the same name.
#pragma once

#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind.h"

namespace copac::bindings {

template <typename S>
class SettingsKeywords {
 public:
  using Setter = std::function<void(S&, pybind11::handle)>;

  explicit SettingsKeywords(std::string owner) : owner_(std::move(owner)) {}

  template <typename F>
  SettingsKeywords& Field(const char* name, F S::*member) {
    attributes_.push_back([name, member](pybind11::class_<S>& cls) {
      cls.def_property_readonly(name, [member](const S& s) { return s.*member; });
    });
    return Keyword(name, Shown(S{}.*member), [member](S& s, pybind11::handle v) { s.*member = v.cast<F>(); });
  }

  template <typename Part, typename F>
  SettingsKeywords& Field(const char* name, Part S::*part, F Part::*member) {
    attributes_.push_back([name, part, member](pybind11::class_<S>& cls) {
      cls.def_property_readonly(name, [part, member](const S& s) { return s.*part.*member; });
    });
    return Keyword(name, Shown(S{}.*part.*member),
                   [part, member](S& s, pybind11::handle v) { s.*part.*member = v.cast<F>(); });
  }

  // A keyword with a setter of its own (one that sets two fields, or takes None), shown with
  // `shown_default` in the docstring.
  SettingsKeywords& Keyword(const char* name, const pybind11::object& shown_default, Setter set) {
    keywords_.push_back({name, std::move(set)});
    doc_ += (doc_.empty() ? "" : ", ") + std::string(name) + "=" + std::string(pybind11::repr(shown_default));
    return *this;
  }

  // __init__(**keywords) and the fields' attributes on the bound class.
  void Def(pybind11::class_<S>& cls) const {
    for (const auto& add : attributes_) add(cls);
    const std::string doc = owner_ + "(" + doc_ + ")";
    const auto keywords = keywords_;
    const std::string owner = owner_;
    cls.def(pybind11::init([keywords, owner](const pybind11::args& args, const pybind11::kwargs& given) {
              if (!args.empty()) throw pybind11::type_error(owner + "() takes keyword arguments only");
              S s;
              for (const auto& [key, value] : given) {
                const std::string name = pybind11::str(key);
                const Entry* entry = nullptr;
                for (const Entry& e : keywords) entry = e.name == name ? &e : entry;
                if (entry == nullptr) {
                  std::string known;
                  for (const Entry& e : keywords) known += (known.empty() ? "" : ", ") + e.name;
                  throw pybind11::type_error(owner + "() has no keyword '" + name + "'; its keywords: " + known);
                }
                try {
                  entry->set(s, value);
                } catch (const pybind11::cast_error&) {
                  throw pybind11::type_error(owner + "." + name + " cannot be " + std::string(pybind11::repr(value)));
                }
              }
              s.Validate();
              return s;
            }),
            doc.c_str());
  }

 private:
  struct Entry {
    std::string name;
    Setter set;
  };

  // float32 defaults as the decimals they were written as (3e-4, not 0.000300000014)
  template <typename F>
  static pybind11::object Shown(const F& value) {
    if constexpr (std::is_same_v<F, float>) {
      return pybind11::cast(Decimal(value));
    } else {
      return pybind11::cast(value);
    }
  }

  std::string owner_;
  std::vector<Entry> keywords_;
  std::string doc_;  // "name=default, ..." in the keywords' order
  std::vector<std::function<void(pybind11::class_<S>&)>> attributes_;
};

// The keywords of a SacSettings or CqlSettings, starting with those the two share (the fields
// rl::RequireActorCriticFields checks, the entropy switch, the seed and the threads).
template <typename S>
SettingsKeywords<S> ActorCriticKeywords(std::string owner) {
  SettingsKeywords<S> keywords(std::move(owner));
  keywords.Field("hidden", &S::hidden)
      .Field("lr", &S::lr)
      .Field("batch_size", &S::batch_size)
      .Field("tau", &S::tau)
      .Field("gamma", &S::gamma)
      .Field("init_alpha", &S::init_alpha)
      .Field("auto_alpha", &S::auto_alpha)
      .Field("seed", &S::seed)
      .Field("threads", &S::threads);
  return keywords;
}

}  // namespace copac::bindings
