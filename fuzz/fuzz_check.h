// What the fuzz targets share: a loader may refuse its input only with std::runtime_error (a
// file's content) or std::invalid_argument (a value at an API boundary) and a message that says
// what is wrong; anything else (another exception, an empty message, a broken property) is a
// finding and aborts, so libFuzzer records the input.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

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

}  // namespace copac::fuzz
