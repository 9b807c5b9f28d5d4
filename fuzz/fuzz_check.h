// What the fuzz targets share: a loader may refuse its input only with std::runtime_error (a
// file's content) or std::invalid_argument (a value at an API boundary) and a message that says
// what is wrong; anything else (another exception, an empty message, a broken property) is a
// finding and aborts, so libFuzzer records the input.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "nn/binary_io.h"

namespace copac::fuzz {

[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

// COPAC_FUZZ_REQUIRE(condition, message): the message (often built with std::to_string) is
// only formed when the condition fails, which keeps the checks off the fuzzers' hot path.
#define COPAC_FUZZ_REQUIRE(condition, message)      \
  do {                                              \
    if (!(condition)) ::copac::fuzz::Fail(message); \
  } while (false)

// A refusal must name something: the context (file or field) and at least a few words.
inline void CheckRefusal(const std::exception& e, const std::string& must_contain) {
  const std::string message = e.what();
  if (message.size() < 12) Fail("refusal without a clear message: '" + message + "'");
  if (!must_contain.empty() && message.find(must_contain) == std::string::npos) {
    Fail("refusal does not name '" + must_contain + "': " + message);
  }
}

// Runs `load`; accepts a clean refusal, aborts on anything else.
template <typename F>
bool LoadOrRefuse(F&& load, const std::string& must_contain) {
  try {
    load();
    return true;
  } catch (const std::runtime_error& e) {
    CheckRefusal(e, must_contain);
  } catch (const std::invalid_argument& e) {
    CheckRefusal(e, "");
  } catch (const std::exception& e) {
    Fail(std::string("unexpected exception type: ") + e.what());
  }
  return false;
}

// The targets that read one object of type T from the whole payload: T::Deserialize must use up
// every byte, and an accepted object must pass `use` (a property it must have, e.g. it steps).
template <typename T, typename Use>
int LoadWholePayload(const uint8_t* data, size_t size, const std::string& context, const std::string& file, Use&& use) {
  nn::BinaryReader in(std::string(reinterpret_cast<const char*>(data), size), context);
  LoadOrRefuse(
      [&] {
        T loaded = T::Deserialize(in);
        in.ExpectEnd();
        use(loaded);
      },
      file);
  return 0;
}

// An accepted state, saved again (`saved`), must load into a fresh object (`load_copy` reads it)
// that saves back the same bytes (`save_copy`): what a loader keeps is what its saver writes.
template <typename LoadCopy, typename SaveCopy>
void RequireResavedStateLoads(const std::string& saved, const std::string& context, LoadCopy&& load_copy,
                              SaveCopy&& save_copy) {
  nn::BinaryReader again(saved, context);
  try {
    load_copy(again);
  } catch (const std::exception& e) {
    Fail(std::string("a re-saved accepted state was refused: ") + e.what());
  }
  COPAC_FUZZ_REQUIRE(save_copy() == saved, "a restored state does not save back identically");
}

}  // namespace copac::fuzz
