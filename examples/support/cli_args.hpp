#pragma once
// CLI11 glue for program_args.hpp: validators that check an option's text before CLI11
// converts it (so "-5" for an unsigned option is refused instead of wrapped to 2^64 - 5,
// "nan" for a double is refused), and program::run(), which parses, answers --help with
// the usage and status 0, turns a parse error into one line and status 1, and runs the
// body under program::guard().
#include <CLI/CLI.hpp>

#include <cstdint>
#include <limits>
#include <string>

#include "program_args.hpp"

namespace program {

/// An integer in [lo, hi] (decimal; a negative value is refused, not wrapped).
inline CLI::Validator integer(long long lo, long long hi = std::numeric_limits<long long>::max()) {
  return CLI::Validator(
      [lo, hi](std::string& s) { return integer_problem(s, lo, hi); },
      hi == std::numeric_limits<long long>::max() ? "INT >= " + std::to_string(lo)
                                                  : "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}
/// An integer >= 0 (a count, a seed): any value of std::uint64_t up to 2^63 - 1.
inline CLI::Validator count() { return integer(0); }

/// A finite number >= lo (or > lo when open_lo) and <= hi.
inline CLI::Validator real(double lo, double hi = std::numeric_limits<double>::max(), bool open_lo = false) {
  return CLI::Validator([lo, hi, open_lo](std::string& s) { return real_problem(s, lo, hi, open_lo); },
                        "finite number");
}
inline CLI::Validator positive() { return real(0, std::numeric_limits<double>::max(), true); }
inline CLI::Validator non_negative() { return real(0); }

/// An output folder that can be created: not empty, not a file, not under a file (the
/// rest, creating it and writing into it, is prepare_output_dir()'s, before any work).
inline CLI::Validator output_dir() {
  return CLI::Validator([](std::string& s) { return output_dir_problem(s); }, "DIR");
}

/// Parses the command line and runs body() (returning the exit status). --help (and
/// --help-all, --version): the usage on stdout, status 0. A parse or validation error:
/// one line "NAME: error: ..." on stderr, status 1. Any exception of the body: the same.
template <class F>
int run(CLI::App& app, int argc, char** argv, F&& body) noexcept {
  const std::string name = app.get_name().empty() && argc > 0 ? std::string(argv[0]) : app.get_name();
  const std::string base = name.substr(name.find_last_of('/') == std::string::npos ? 0 : name.find_last_of('/') + 1);
  return guard(base.c_str(), [&]() -> int {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) return app.exit(e);  // --help: usage on stdout, status 0
      usage_fail(e.what(), " (see --help)");
    }
    return body();
  });
}

}  // namespace program
