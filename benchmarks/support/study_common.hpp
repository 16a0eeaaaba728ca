#pragma once
// What the speed-against-accuracy studies (benchmarks/study_*.cpp, issue 7) share: the
// --quick / --full switch and output folder, wall-clock timing, CSV files with a comment
// line saying what was run, and the distance between two profiles.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "grainline/core/error.hpp"
#include "program_args.hpp"  // examples/support: strict numbers, output folder, main wrapper

namespace grainline::bench {

struct StudyArgs {
  bool full = false;                       // --full: the sizes of docs/speed-accuracy.md; default quick
  std::string out = "docs/speed-accuracy"; // --out DIR
  int seeds = 0;                           // --seeds S (0 = the study's default for its size)
  int particles = 0;                       // --particles N (0 = the study's default)
};

inline StudyArgs parse_study_args(int argc, char** argv) {
  StudyArgs a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) program::usage_fail(k, " needs a value (see --help)");
      return argv[++i];
    };
    if (k == "--full") a.full = true;
    else if (k == "--quick") a.full = false;
    else if (k == "--out") a.out = val();
    else if (k == "--seeds") a.seeds = static_cast<int>(program::parse_integer(k, val(), 0, 1000000));
    else if (k == "--particles") a.particles = static_cast<int>(program::parse_integer(k, val(), 0, 100000000));
    else if (k == "--help" || k == "-h") {
      std::printf("usage: %s [--quick|--full] [--out DIR] [--seeds S] [--particles N]\n", argv[0]);
      std::exit(0);
    } else {
      program::usage_fail("unknown option ", k, " (usage: [--quick|--full] [--out DIR] [--seeds S] [--particles N])");
    }
  }
  program::prepare_output_dir("--out", a.out);
  return a;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class F>
double time_it(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return seconds_since(t0);
}

/// A CSV file in the output folder, first line a comment naming the study and its size.
inline std::ofstream open_csv(const StudyArgs& a, const std::string& name, const std::string& what) {
  const std::string path = a.out + "/" + name;
  std::ofstream f(path);
  require(f.good(), "cannot write ", path, " (does the folder exist?)");
  f << "# grainline " << what << " (" << (a.full ? "full" : "quick")
    << " size; 2-core VM shared with other jobs: timings are noisy)\n";
  f.precision(8);
  return f;
}

/// Relative L2 distance |a - b| / |b| over the points where both are finite (profiles
/// are NaN where a window holds no sample).
inline double profile_rel_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    if (!std::isfinite(a[k]) || !std::isfinite(b[k])) continue;
    num += (a[k] - b[k]) * (a[k] - b[k]);
    den += b[k] * b[k];
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

/// Point-by-point mean of profiles (NaN where no profile has a value).
inline std::vector<double> mean_profile(const std::vector<std::vector<double>>& ps) {
  if (ps.empty()) return {};
  std::vector<double> m(ps[0].size(), 0.0), n(ps[0].size(), 0.0);
  for (const auto& p : ps)
    for (std::size_t k = 0; k < m.size() && k < p.size(); ++k)
      if (std::isfinite(p[k])) m[k] += p[k], n[k] += 1;
  for (std::size_t k = 0; k < m.size(); ++k) m[k] = n[k] > 0 ? m[k] / n[k] : std::nan("");
  return m;
}

/// Noise floor of the distance between two ensemble means of n realizations each:
/// sqrt(2/n) times the spread of single realizations about their mean (0 for n < 2).
inline double noise_floor(const std::vector<std::vector<double>>& xs, const std::vector<double>& mean) {
  if (xs.size() < 2) return 0;
  double s2 = 0;
  for (const auto& x : xs) s2 += std::pow(profile_rel_l2(x, mean), 2);
  const double n = static_cast<double>(xs.size());
  return std::sqrt(s2 / (n - 1)) * std::sqrt(2.0 / n);
}

}  // namespace grainline::bench
