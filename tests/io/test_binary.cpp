// The checkpoint archive's reader on empty blocks: a zero-byte read is a no-op. memcpy
// from or to a null pointer is undefined behaviour even for 0 bytes, and the loader did it
// on every load with an empty extra block (an empty vector's data() is null). Only a
// UBSan build sees the difference (scripts/fuzz.sh builds one); here the no-op is pinned.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "grainline/io/binary.hpp"

using namespace grainline;

TEST_CASE("binary reader: a zero-byte read into a null pointer is a no-op (at the end of an empty block or not)") {
  auto r = io::BinaryReader::from_bytes({}, "empty block");
  std::vector<unsigned char> none;
  r.raw(none.data(), 0);
  CHECK(r.at_end());
  unsigned char one = 0;
  CHECK_THROWS_WITH_AS(r.raw(&one, 1), doctest::Contains("ends early"), grainline::Error);

  io::BinaryWriter w;
  w.put(std::string());
  w.put<std::uint64_t>(7);
  const auto path = (std::filesystem::temp_directory_path() / "grainline_binary_empty.bin").string();
  w.save(path, "GRAINLINE-TEST", 1);
  auto b = io::BinaryReader::load(path, "GRAINLINE-TEST", 1);
  CHECK(b.get_string().empty());
  b.raw(none.data(), 0);
  CHECK(b.get<std::uint64_t>() == 7);
  CHECK(b.at_end());
  std::filesystem::remove(path);
}

TEST_CASE("binary reader: a bool byte other than 0 or 1 is refused (loading it as a bool is undefined behaviour)") {
  io::BinaryWriter w;
  w.put(true);
  w.put(false);
  w.put<unsigned char>(114);  // what the checkpoint fuzzer fed the loader first
  const auto path = (std::filesystem::temp_directory_path() / "grainline_binary_bool.bin").string();
  w.save(path, "GRAINLINE-TEST", 1);
  auto r = io::BinaryReader::load(path, "GRAINLINE-TEST", 1);
  CHECK(r.get<bool>());
  CHECK_FALSE(r.get<bool>());
  CHECK_THROWS_WITH_AS(r.get<bool>(), doctest::Contains("byte 114 at offset 2 is not a bool"), grainline::Error);
  std::filesystem::remove(path);
}
