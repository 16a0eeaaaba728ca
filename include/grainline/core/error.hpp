#pragma once
// One exception type for everything a user can get wrong or a run can hit. The message
// names the problem and, where there is one, the fix.
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace grainline {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
template <class... Args>
std::string concat(Args&&... args) {
  std::ostringstream os;
  os.precision(6);
  (os << ... << std::forward<Args>(args));
  return os.str();
}
}  // namespace detail

/// Throws grainline::Error with the streamed arguments as the message.
template <class... Args>
[[noreturn]] void fail(Args&&... args) {
  throw Error(detail::concat(std::forward<Args>(args)...));
}

template <class... Args>
void require(bool condition, Args&&... args) {
  if (!condition) fail(std::forward<Args>(args)...);
}

}  // namespace grainline
