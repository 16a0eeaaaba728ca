// The argument checks every program shares (examples/support/program_args.hpp): strict
// numbers, output folders checked (and nothing left behind when refused), and the main
// wrapper that turns every exception into one line and exit status 1.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "program_args.hpp"
#include "run_checks.hpp"

namespace fs = std::filesystem;

namespace {
std::string usage_error_of(auto&& f) {
  try {
    f();
  } catch (const program::UsageError& e) {
    return e.what();
  }
  return "";
}
fs::path scratch(const char* name) {
  const auto p = fs::temp_directory_path() / ("grainline_program_args_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
}  // namespace

TEST_CASE("program args: integers are parsed whole and decimal and in range - negative counts refused (not wrapped)") {
  CHECK(program::parse_integer("--n", "42", 0, 100) == 42);
  CHECK(program::parse_integer("--n", "+7", 0, 100) == 7);
  CHECK(program::parse_integer("--n", "-3", -5, 5) == -3);
  CHECK(usage_error_of([] { program::parse_integer("--particles", "-5", 1, 1000); }) ==
        "--particles: '-5' is out of range (must be an integer in [1, 1000])");
  CHECK(usage_error_of([] { program::parse_integer("--seed", "-1", 0, std::numeric_limits<long long>::max()); }) ==
        "--seed: '-1' is out of range (must be an integer >= 0)");
  for (const char* bad : {"abc", "", "1e3", "12x", "0x10", " 5", "5 ", "--", "1.0"})
    CHECK_MESSAGE(usage_error_of([&] { program::parse_integer("--steps", bad, 0, 100); }).find("--steps: '") == 0,
                  bad);
  CHECK(usage_error_of([] { program::parse_integer("--n", "010", 0, 100); }).find("leading zeros") !=
        std::string::npos);
  CHECK(usage_error_of([] { program::parse_integer("--n", "99999999999999999999", 0, 100); })
            .find("out of range") != std::string::npos);
}

TEST_CASE("program args: numbers are parsed whole and finite - ranges open or closed") {
  CHECK(program::parse_real("--kn", "1e5", 0, 1e300, true) == 1e5);
  CHECK(program::parse_positive("--cell", "0.01") == 0.01);
  CHECK(usage_error_of([] { program::parse_positive("--kn", "nan"); }) == "--kn: 'nan' is not a finite number");
  CHECK(usage_error_of([] { program::parse_positive("--kn", "inf"); }) == "--kn: 'inf' is not a finite number");
  CHECK(usage_error_of([] { program::parse_positive("--kn", "1e999"); }) == "--kn: '1e999' is not a finite number");
  CHECK(usage_error_of([] { program::parse_positive("--kn", "1e5xyz"); }) == "--kn: '1e5xyz' is not a number");
  CHECK(usage_error_of([] { program::parse_positive("--kn", ""); }) == "--kn: '' is not a number");
  CHECK(usage_error_of([] { program::parse_positive("--kn", "-1e5"); }) == "--kn: '-1e5' must be > 0");
  CHECK(usage_error_of([] { program::parse_positive("--kn", "0"); }) == "--kn: '0' must be > 0");
  CHECK(program::parse_real("--base", "0", 0, 10) == 0);
  CHECK(usage_error_of([] { program::parse_real("--base", "11", 0, 10); }) == "--base: '11' must be >= 0 and <= 10");
  CHECK(program::real_problem("0.5", 0, 1).empty());
}

TEST_CASE("program args: an output folder that is empty or a file or under a file is refused and nothing is created") {
  const auto dir = scratch("out");
  const auto file = dir / "a_file";
  std::ofstream(file) << "x";
  CHECK(usage_error_of([] { program::prepare_output_dir("--out", ""); }) == "--out: the output folder is empty ('')");
  CHECK(usage_error_of([&] { program::prepare_output_dir("--out", file.string()); }) ==
        "--out: '" + file.string() + "' is a file, not a folder");
  CHECK(usage_error_of([&] { program::prepare_output_dir("--out", (file / "x" / "y").string()); }) ==
        "--out: '" + (file / "x" / "y").string() + "' lies under '" + file.string() +
            "', which is a file, not a folder");
  // A folder that can be made is made, and left with nothing in it (the probe is removed).
  const auto ok = dir / "new" / "deeper";
  program::prepare_output_dir("--out", ok.string());
  CHECK(fs::is_directory(ok));
  CHECK(fs::is_empty(ok));
  // Nothing but the file and the folder made above.
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path() == file || e.path() == dir / "new";
  CHECK(n == 2);
  if (fs::is_directory("/sys/kernel")) {
    // Writable by its permissions for root, yet nothing can be written there.
    CHECK(usage_error_of([] { program::prepare_output_dir("--out", "/sys/kernel"); }) ==
          "--out: cannot write into the output folder '/sys/kernel'");
    CHECK(usage_error_of([] { program::prepare_output_dir("--out", "/sys/kernel/grainline/x"); })
              .find("--out: cannot create the output folder '/sys/kernel/grainline/x'") == 0);
    CHECK_FALSE(fs::exists("/sys/kernel/grainline"));
  }
  fs::remove_all(dir.parent_path());
}

TEST_CASE("program args: the main wrapper turns every exception into one line and status 1 - a body's status passes") {
  CHECK(program::guard("t", [] { return 0; }) == 0);
  CHECK(program::guard("t", [] { return 3; }) == 3);
  CHECK(program::guard("t", []() -> int { throw program::UsageError("--x: bad"); }) == 1);
  CHECK(program::guard("t", []() -> int { grainline::fail("two\nlines"); }) == 1);
  CHECK(program::guard("t", []() -> int { throw std::bad_alloc(); }) == 1);
  CHECK(program::guard("t", []() -> int {
          throw fs::filesystem_error("create_directories", fs::path("/x"), std::make_error_code(std::errc::not_a_directory));
        }) == 1);
  CHECK(program::guard("t", []() -> int { throw std::length_error("vector"); }) == 1);
  CHECK(program::guard("t", []() -> int { throw 42; }) == 1);
}

TEST_CASE("run checks: a pile that lost more than half of its grains (a silo more than 1 in 1000) failed") {
  using scene_run::check_kept;
  using scene_run::Holds;
  CHECK_NOTHROW(check_kept(Holds::pile, 3000, 540, 2460));  // the default 3D pile: 18 % off its small base
  CHECK_NOTHROW(check_kept(Holds::pile, 1500, 750, 750));   // exactly half: still a pile
  CHECK_THROWS_WITH_AS(check_kept(Holds::pile, 1500, 751, 749), doctest::Contains("751 of 1500 poured grains left"),
                       grainline::Error);
  CHECK_THROWS_WITH_AS(check_kept(Holds::pile, 20, 20, 0), doctest::Contains("20 of 20 poured grains left the domain and 0 rest"),
                       grainline::Error);
  CHECK_THROWS_AS(check_kept(Holds::pile, 20, 0, 0), grainline::Error);  // nothing rests
  CHECK_NOTHROW(check_kept(Holds::silo, 5000, 0, 5000));
  CHECK_NOTHROW(check_kept(Holds::silo, 5000, 5, 4995));
  CHECK_THROWS_WITH_AS(check_kept(Holds::silo, 5000, 6, 4994), doctest::Contains("silo's walls and base must hold"),
                       grainline::Error);
  CHECK_THROWS_AS(check_kept(Holds::silo, 30, 30, 0), grainline::Error);
}
