#pragma once
// The message of the grainline::Error a call throws ("" if it throws none), so tests can
// check what the user is told.
#include <string>

#include "grainline/core/error.hpp"

namespace grainline::test {

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const grainline::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace grainline::test
