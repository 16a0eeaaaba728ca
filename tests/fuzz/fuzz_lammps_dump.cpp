// libFuzzer target: the LAMMPS dump reader (io/lammps_dump.hpp) on arbitrary bytes. The
// input is written to a temporary file and read as a 2D and as a 3D atom dump; an input
// holding a line "#PAIRS" is split there into an atom dump and a pair (compute local)
// dump and read as the pair. The reader may refuse (grainline::Error, with file:line:col);
// any other exception, crash or sanitizer report is a finding.
// Built by -DGRAINLINE_FUZZ=ON with clang; run by scripts/fuzz.sh.
#include <grainline/io/lammps_dump.hpp>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

namespace {
std::string temp_path(const char* what) {
  return "/tmp/grainline-fuzz-dump-" + std::to_string(::getpid()) + "-" + what;
}
void write(const std::string& path, std::string_view bytes) {
  std::ofstream os(path, std::ios::binary | std::ios::trunc);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
template <class F>
void refused_ok(F&& f) {
  try {
    f();
  } catch (const grainline::Error&) {
    // A refusal with a message is the reader doing its job.
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::string atoms = temp_path("atoms"), pairs = temp_path("pairs");
  const auto split = all.find("#PAIRS\n");
  grainline::io::LammpsReadOptions opt;
  opt.type_roles = {{2, grainline::Role::base}};
  if (split == std::string_view::npos) {
    write(atoms, all);
    refused_ok([&] { (void)grainline::io::read_lammps_dump<2>(atoms, opt); });
    refused_ok([&] { (void)grainline::io::read_lammps_dump<3>(atoms, opt); });
  } else {
    write(atoms, all.substr(0, split));
    write(pairs, all.substr(split + 7));
    refused_ok([&] { (void)grainline::io::read_lammps_dump<2>(atoms, pairs, opt); });
  }
  return 0;
}
