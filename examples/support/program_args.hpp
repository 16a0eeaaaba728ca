#pragma once
// What every program (examples/*.cpp, examples/paper/, benchmarks/*.cpp) does with its
// command line before any work: numbers parsed strictly (the whole text, finite, in
// range; an integer that cannot be negative is refused when negative, not wrapped to
// 2^64 - 5), output folders checked (not empty, not a file, not under a file, writable),
// and a main wrapper that turns every exception into one line on stderr and exit status 1.
//
// Messages name the option and the value ("--kn nan: not a finite number"). CLI11 glue
// (validators built on these functions, --help) is in cli_args.hpp; the benchmarks, which
// parse by hand, use this header alone.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <unistd.h>

#include "grainline/core/error.hpp"

namespace program {

/// A command line that cannot be run: a bad value, an unknown option, a missing argument.
class UsageError : public grainline::Error {
 public:
  using grainline::Error::Error;
};

template <class... Args>
[[noreturn]] void usage_fail(Args&&... args) {
  throw UsageError(grainline::detail::concat(std::forward<Args>(args)...));
}

// ------------------------------------------------------------------- problems of a value
// Each returns "" when the text is acceptable, else what is wrong with it (without the
// option's name, so CLI11 validators and the hand-written parsers can both prefix it).

/// A decimal integer in [lo, hi]: optional sign, digits only (no "0x", no leading zeros,
/// which CLI11 would read as octal, no trailing text).
inline std::string integer_problem(std::string_view text, long long lo, long long hi, long long* out = nullptr) {
  using grainline::detail::concat;
  const std::string range = hi == std::numeric_limits<long long>::max()
                                ? concat("must be an integer >= ", lo)
                                : concat("must be an integer in [", lo, ", ", hi, "]");
  std::string_view digits = text;
  if (!digits.empty() && (digits[0] == '-' || digits[0] == '+')) digits.remove_prefix(1);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string_view::npos)
    return concat("'", text, "' is not an integer (", range, ")");
  if (digits.size() > 1 && digits[0] == '0') return concat("'", text, "': write the integer without leading zeros");
  long long v = 0;
  const char* b = text.data() + (text[0] == '+' ? 1 : 0);
  const auto [p, ec] = std::from_chars(b, text.data() + text.size(), v);
  if (ec != std::errc{} || p != text.data() + text.size() || v < lo || v > hi)
    return concat("'", text, "' is out of range (", range, ")");
  if (out) *out = v;
  return "";
}

/// A finite number in [lo, hi] (strict: the whole text; "nan", "inf", "1e5xyz" refused).
/// open_lo: lo itself excluded (for "> 0").
inline std::string real_problem(std::string_view text, double lo, double hi, bool open_lo = false,
                                double* out = nullptr) {
  using grainline::detail::concat;
  double v = 0;
  const char* b = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
  const auto [p, ec] = std::from_chars(b, text.data() + text.size(), v);
  if (text.empty() || ec == std::errc::invalid_argument || p != text.data() + text.size())
    return concat("'", text, "' is not a number");
  if (ec == std::errc::result_out_of_range || !std::isfinite(v)) return concat("'", text, "' is not a finite number");
  const bool below = open_lo ? !(v > lo) : !(v >= lo);
  if (below || v > hi)
    return concat("'", text, "' must be ", open_lo ? "> " : ">= ", lo,
                  hi < std::numeric_limits<double>::max() ? concat(" and <= ", hi) : std::string());
  if (out) *out = v;
  return "";
}

// ------------------------------------------------------------- parsers for hand-written CLIs

inline long long parse_integer(std::string_view option, std::string_view text, long long lo, long long hi) {
  long long v = 0;
  if (auto p = integer_problem(text, lo, hi, &v); !p.empty()) usage_fail(option, ": ", p);
  return v;
}
inline double parse_real(std::string_view option, std::string_view text, double lo, double hi,
                         bool open_lo = false) {
  double v = 0;
  if (auto p = real_problem(text, lo, hi, open_lo, &v); !p.empty()) usage_fail(option, ": ", p);
  return v;
}
inline double parse_positive(std::string_view option, std::string_view text) {
  return parse_real(option, text, 0, std::numeric_limits<double>::max(), true);
}

/// Checks of values already parsed (defaults that a later computation made, pairs of
/// options): finite and in range, naming the option.
inline void check_real(std::string_view option, double v, double lo, double hi, bool open_lo = false) {
  const bool ok = std::isfinite(v) && (open_lo ? v > lo : v >= lo) && v <= hi;
  if (!ok) usage_fail(option, ": ", v, open_lo ? " must be > " : " must be >= ", lo,
                      hi < std::numeric_limits<double>::max() ? grainline::detail::concat(" and <= ", hi) : "");
}

// ----------------------------------------------------------------------- output folders

/// Checks that `dir` can be the output folder, and creates it: refused (UsageError naming
/// the option and the path, nothing created) when it is empty, is a file, lies under a
/// file, or cannot be created or written into (a probe file is created and removed).
/// Call it after the other options are checked and before any work.
inline std::filesystem::path check_output_dir(std::string_view option, const std::string& dir);

inline void prepare_output_dir(std::string_view option, const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path path(dir);
  std::error_code ec;
  const fs::path existing = check_output_dir(option, dir);
  // Folders this call creates, outermost first, so that a refusal removes them again.
  std::vector<fs::path> created;
  for (fs::path p = path; !p.empty() && p != existing && !fs::exists(p, ec); p = p.parent_path()) {
    created.insert(created.begin(), p);
    if (p == p.parent_path()) break;
  }
  auto undo = [&] {
    for (auto it = created.rbegin(); it != created.rend(); ++it) fs::remove(*it, ec);
  };
  fs::create_directories(path, ec);
  if (ec) {
    const std::string why = ec.message();
    undo();
    usage_fail(option, ": cannot create the output folder '", dir, "' (", why, ")");
  }
  // Writable? Permissions do not tell (root, read-only mounts, /sys): try it.
  const fs::path probe = path / (".grainline-write-test-" + std::to_string(::getpid()));
  bool ok = false;
  {
    std::ofstream os(probe);
    ok = static_cast<bool>(os) && static_cast<bool>(os << 'x') && static_cast<bool>(os.flush());
  }
  fs::remove(probe, ec);
  if (!ok) {
    undo();
    usage_fail(option, ": cannot write into the output folder '", dir, "'");
  }
}

/// The checks of prepare_output_dir() that create nothing: "" when `dir` may be the output
/// folder, else what is wrong (empty, a file, under a file). `existing`: the nearest part
/// of the path that exists.
inline std::string output_dir_problem(const std::string& dir, std::filesystem::path* existing_out = nullptr) {
  namespace fs = std::filesystem;
  if (dir.empty()) return "the output folder is empty ('')";
  const fs::path path(dir);
  std::error_code ec;
  fs::path existing = path;
  while (!existing.empty() && !fs::exists(fs::symlink_status(existing, ec))) {
    if (existing == existing.parent_path()) break;
    existing = existing.parent_path();
  }
  if (existing.empty()) existing = ".";
  if (!fs::is_directory(existing, ec)) {
    if (existing == path) return "'" + dir + "' is a file, not a folder";
    return "'" + dir + "' lies under '" + existing.string() + "', which is a file, not a folder";
  }
  if (existing_out) *existing_out = existing;
  return "";
}
inline std::filesystem::path check_output_dir(std::string_view option, const std::string& dir) {
  std::filesystem::path existing;
  if (auto p = output_dir_problem(dir, &existing); !p.empty()) usage_fail(option, ": ", p);
  return existing;
}

/// Checks that an input file exists and is a readable file (before any work).
inline void check_input_file(std::string_view what, const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (file.empty()) usage_fail(what, ": the file name is empty");
  if (!fs::exists(file, ec)) usage_fail(what, ": '", file, "': no such file");
  if (fs::is_directory(file, ec)) usage_fail(what, ": '", file, "' is a folder, not a file");
  std::ifstream is(file);
  if (!is) usage_fail(what, ": '", file, "' cannot be read");
}

// ------------------------------------------------------------------------- main wrapper

/// Runs a program's body (returning its exit status) and turns every exception into one
/// line on stderr, "NAME: error: ...", and exit status 1.
template <class F>
int guard(const char* name, F&& body) noexcept {
  const auto say = [name](const char* what, const char* msg) {
    std::string m = msg ? msg : "";
    for (auto& c : m)
      if (c == '\n') c = ' ';  // one line
    std::fprintf(stderr, "%s: %s%s\n", name, what, m.c_str());
  };
  try {
    return body();
  } catch (const UsageError& e) {
    say("error: ", e.what());
  } catch (const grainline::Error& e) {
    say("error: ", e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    say("error: file system: ", e.what());
  } catch (const std::bad_alloc&) {
    say("error: out of memory (the scene or grid is too large for this machine)", "");
  } catch (const std::exception& e) {
    say("error: ", e.what());
  } catch (...) {
    say("error: unknown exception", "");
  }
  return 1;
}

}  // namespace program
