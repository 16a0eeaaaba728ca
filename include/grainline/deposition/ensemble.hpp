#pragma once
// Independent realizations on all cores. Realization k is given its own seed, derived
// from the ensemble seed and k only, so its result does not depend on how many threads
// run the ensemble or in which order they pick realizations up.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"

namespace grainline::deposition {

/// Seed of realization k of an ensemble seeded with `seed` (a splitmix of both).
inline std::uint64_t realization_seed(std::uint64_t seed, std::uint64_t k) { return Rng::stream(seed, k).next(); }

struct EnsembleOptions {
  std::uint64_t seed = 1;
  unsigned threads = 0;  // 0 = all hardware threads
  /// Called (serialised) when a realization finishes: (done, total, seconds since start).
  std::function<void(std::size_t, std::size_t, double)> progress;
};

/// Runs f(k, seed_k) for k = 0 .. count-1 on a pool of threads and returns the results in
/// order of k. An exception in one realization stops the others from starting and is
/// rethrown (the first one, by realization index).
template <class F>
auto run_ensemble(std::size_t count, F&& f, const EnsembleOptions& opt = {}) {
  using R = decltype(f(std::size_t{0}, std::uint64_t{0}));
  std::vector<std::optional<R>> results(count);  // R need not be default-constructible
  std::vector<std::exception_ptr> errors(count);
  unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(count, 1)));
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    while (!failed) {
      const std::size_t k = next++;
      if (k >= count) break;
      try {
        results[k] = f(k, realization_seed(opt.seed, k));
      } catch (...) {
        errors[k] = std::current_exception();
        failed = true;
      }
      const std::size_t d = ++done;
      if (opt.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        opt.progress(d, count, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  std::vector<R> out;
  out.reserve(count);
  for (auto& r : results) out.push_back(std::move(*r));
  return out;
}

/// A progress line on stderr: "[ 12/100] 12 % 3.4 min, about 25 min left".
inline void print_progress(const char* what, std::size_t done, std::size_t total, double seconds) {
  const double left = done ? seconds * (total - done) / done : 0;
  std::fprintf(stderr, "\r[%4zu/%zu] %s %3.0f %%  %.1f min elapsed, about %.1f min left   ", done, total, what,
               100.0 * done / total, seconds / 60, left / 60);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace grainline::deposition
