// io::replace_file, what checkpoints and per-realization summaries are written with: the
// new content whole, or the old file untouched and no temporary left behind, with an error
// that names the file.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../support/errors.hpp"
#include "grainline/io/replace_file.hpp"

using namespace grainline;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream is(path);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}
// Files in `dir` whose name starts with `stem`.
int files_starting(const fs::path& dir, const std::string& stem) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind(stem, 0) == 0;
  return n;
}
}  // namespace

TEST_CASE("replace_file: the new text whole, or the old file untouched and no temporary left") {
  const fs::path dir = fs::path(GRAINLINE_TEST_TMP_DIR) / "replace_file";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "summary.txt").string();
  io::replace_file(path, std::string_view("status=ok\nend=1\n"));
  CHECK(slurp(path) == "status=ok\nend=1\n");
  io::replace_file(path, std::string_view("second\n"));  // over an existing file
  CHECK(slurp(path) == "second\n");
  // A writer that fails halfway (a full disk): refused, the old content stays, the
  // half-written temporary is removed.
  const std::string failed = test::error_of([&] {
    io::replace_file(path, [](std::FILE* f) {
      std::fputs("half", f);
      return false;
    });
  });
  CHECK(failed.find("'" + path + "' was not changed") != std::string::npos);
  CHECK(slurp(path) == "second\n");
  CHECK(files_starting(dir, "summary.txt") == 1);
  // A folder that does not exist: the error names it.
  const std::string nowhere = (dir / "missing" / "x.txt").string();
  CHECK(test::error_of([&] { io::replace_file(nowhere, std::string_view("x")); }).find("must exist and be writable") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(nowhere));
  io::replace_file(path, std::string_view());  // empty text: an empty file
  CHECK(fs::file_size(path) == 0);
}
