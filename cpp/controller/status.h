// What the controller's calls report instead of throwing: firmware has no exception runtime to
// lean on, and a decision step must never unwind.
#pragma once

namespace copac::controller {

enum class Status {
  kOk = 0,
  kNotInitialised,        // Step before a successful Init
  kBadSettings,           // a settings field out of range (the message names it)
  kFileUnreadable,        // cannot open or read a model file
  kFileCorrupt,           // wrong magic, version, size, checksum or contents (the message names the field)
  kShapeMismatch,         // f-hat and the critics do not fit each other or the settings
  kNonFiniteObservation,  // Step got NaN or inf: the stimulation is the envelope's zero
};

inline const char* StatusName(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kNotInitialised: return "not initialised";
    case Status::kBadSettings: return "bad settings";
    case Status::kFileUnreadable: return "file unreadable";
    case Status::kFileCorrupt: return "file corrupt";
    case Status::kShapeMismatch: return "shape mismatch";
    case Status::kNonFiniteObservation: return "non-finite observation";
  }
  return "unknown";
}

}  // namespace copac::controller
