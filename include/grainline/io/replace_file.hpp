#pragma once
// Replacing a file whole or not at all: the content goes to a temporary of its own (named
// after the process and a counter, so two writers never share one), is flushed to disk, and
// is then renamed over the target. A crash, a kill or a full disk during the write leaves
// the previous file as it was, and a file under the final name is always complete: what a
// long job's checkpoints and per-realization summaries need to be resumable.
#include <atomic>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

#include "grainline/core/error.hpp"

namespace grainline::io {

namespace detail {
inline long process_id() {
#if __has_include(<unistd.h>)
  return static_cast<long>(::getpid());
#else
  return 0;
#endif
}
inline bool sync_to_disk(std::FILE* f) {
#if __has_include(<unistd.h>)
  return ::fsync(::fileno(f)) == 0;
#else
  (void)f;
  return true;
#endif
}
}  // namespace detail

/// Replaces `path` by what write(FILE*) writes; write returns false when a write failed.
/// Errors name the file and say that `path` was not changed.
template <class Write>
  requires std::invocable<Write&, std::FILE*>
void replace_file(const std::string& path, Write&& write) {
  static std::atomic<std::uint64_t> counter{0};
  const std::string tmp =
      path + ".partial." + std::to_string(detail::process_id()) + "." + std::to_string(counter++);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  require(f != nullptr, "cannot open '", tmp, "' for writing (the folder of '", path, "' must exist and be writable)");
  bool ok = write(f);
  ok = ok && std::fflush(f) == 0 && detail::sync_to_disk(f);
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    fail("writing '", tmp, "' failed (disk full?); '", path, "' was not changed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    fail("cannot rename '", tmp, "' to '", path, "'; '", path, "' was not changed");
  }
}

/// Replaces `path` by `text`.
inline void replace_file(const std::string& path, std::string_view text) {
  replace_file(path, [&](std::FILE* f) { return text.empty() || std::fwrite(text.data(), 1, text.size(), f) == text.size(); });
}

}  // namespace grainline::io
