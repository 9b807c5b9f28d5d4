// Settings records (base/settings_record.h) as Python dicts: what every settings class's
// as_dict returns and the runners write into config.yaml.
#include <pybind11/stl.h>

#include "bind.h"

namespace py = pybind11;

namespace copac::bindings {

py::dict RecordToDict(const SettingsRecord& record) {
  py::dict out;
  for (const auto& [name, value] : record.fields()) {
    // "a.b.c": the dicts a and a.b, made on first use, hold c
    py::dict into = out;
    size_t start = 0;
    for (size_t dot = name.find('.'); dot != std::string::npos; dot = name.find('.', start)) {
      const py::str part(name.substr(start, dot - start));
      if (!into.contains(part)) into[part] = py::dict();
      into = into[part].cast<py::dict>();
      start = dot + 1;
    }
    const py::str leaf(name.substr(start));
    std::visit([&](const auto& v) { into[leaf] = py::cast(v); }, value);
  }
  return out;
}

}  // namespace copac::bindings
