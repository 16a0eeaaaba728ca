// The paper's Fig. 5 done properly: error of the Monte Carlo RW base stress against the
// exact sweep (its RW^i -> infinity limit) for RW^i = 1 .. 1000, with the wall time of
// each, and the exact sweep's own time; on a 2D narrow-source pile of a few thousand
// disks. Also: bit-identity of 1 vs 2 threads, the continuum limit's distance to the RW,
// and the central-dip measure over a small ensemble of piles.
//
//   random_walk_convergence [--particles N] [--seeds S] [--ensemble E] [--out DIR] [--dem]
// --dem: the piles are DEM narrow-source piles poured by the engine (deposition/scenes.hpp)
// instead of ballistic (Visscher-Bolsterli) piles; slower to make, the real thing.
// Writes DIR/random_walk_convergence.csv and DIR/random_walk_profiles.csv;
// scripts/plot_random_walk_convergence.py draws them.
#include "program_args.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "ballistic_deposition.hpp"
#include "grainline/deposition/scenes.hpp"
#include "grainline/analysis/drift_diffusion.hpp"
#include "grainline/analysis/profiles.hpp"
#include "grainline/analysis/random_walk.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class F>
double time_it(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return seconds_since(t0);
}

double rel_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!std::isfinite(a[k]) || !std::isfinite(b[k])) continue;
    num += (a[k] - b[k]) * (a[k] - b[k]);
    den += b[k] * b[k];
  }
  return std::sqrt(num / den);
}

double max_rel(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0, peak = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!std::isfinite(a[k]) || !std::isfinite(b[k])) continue;
    m = std::max(m, std::abs(a[k] - b[k]));
    peak = std::max(peak, std::abs(b[k]));
  }
  return m / peak;
}

bool g_dem = false;

// The one place the benchmark's piles come from.
analysis::ContactNetwork<2> make_pile(int particles, std::uint64_t seed) {
  if (!g_dem) return bench::make_benchmark_pile(particles, seed);
  deposition::PileConfig c;
  c.particles = static_cast<std::uint64_t>(particles);
  c.seed = seed;
  auto dep = deposition::make_pile_2d(c);
  deposition::pour_and_settle(dep.sim, dep.inserter);
  return dep.sim.network();
}

/// The command line; false for --help.
bool parse_args(int argc, char** argv, int& particles, int& seeds, int& ensemble, std::string& out) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) program::usage_fail(a, " needs a value (see --help)");
      return argv[++i];
    };
    if (a == "--particles") particles = static_cast<int>(program::parse_integer(a, next(), 1, 100000000));
    else if (a == "--seeds") seeds = static_cast<int>(program::parse_integer(a, next(), 1, 1000000));
    else if (a == "--ensemble") {
      // 0 skips the dip ensemble (docs/random-walk.md's DEM run); a jackknife needs >= 2 piles.
      ensemble = static_cast<int>(program::parse_integer(a, next(), 0, 1000000));
      if (ensemble == 1) program::usage_fail("--ensemble: 1 pile has no jackknife error; give 0 (no ensemble) or >= 2");
    }
    else if (a == "--out") out = next();
    else if (a == "--dem") g_dem = true;
    else if (a == "--help" || a == "-h") {
      std::printf("usage: %s [--particles N] [--seeds S] [--ensemble E (0: none, default 20)] [--out DIR] [--dem]\n",
                  argv[0]);
      return false;
    } else {
      program::usage_fail("unknown option ", a, " (usage: [--particles N] [--seeds S] [--ensemble E] [--out DIR] [--dem])");
    }
  }
  return true;
}

/// What the Monte Carlo runs are measured against: the pile, its graph, the exact sweep
/// and its base-stress profile.
struct Reference {
  const ContactNetwork<2>& net;
  const DownwardGraph<2>& g;
  const RandomWalkResult& ex;
  const std::vector<double>& coords;
  const BaseStressOptions<2>& bo;
  const Profile& p_exact;
  double t_exact, t_graph;
};

/// Monte Carlo at RW^i = 1 ... 1000 over `seeds` seeds: the error of the base-stress profile
/// and of the per-particle loads, printed and in random_walk_convergence.csv. Returns seed
/// 1's profiles at RW^i = 1, 25, 1000.
std::vector<std::vector<double>> monte_carlo_table(const Reference& ref, int particles, int seeds,
                                                   const std::string& out) {
  const auto& net = ref.net;  // plain references: lambdas capture them (clang < 16 cannot
  const auto& g = ref.g;      // capture structured bindings)
  const auto& ex = ref.ex;
  const auto& coords = ref.coords;
  const auto& bo = ref.bo;
  const auto& p_exact = ref.p_exact;
  const double t_exact = ref.t_exact, t_graph = ref.t_graph;
  // Monte Carlo: error of the base-stress profile and of the per-particle loads.
  const std::vector<int> rws{1, 2, 5, 10, 25, 50, 100, 250, 500, 1000};
  std::ofstream csv(out + "/random_walk_convergence.csv");
  csv << "# grainline random_walk_convergence: 2D " << (g_dem ? "DEM (make_pile_2d, narrow source a)" : "ballistic")
      << " narrow-source pile, " << particles
      << " disks, seeds " << seeds << ", 1 thread\n";
  csv << "walks_per_source,seeds,time_mean_s,time_min_s,steps_per_walk,profile_rel_l2_mean,"
         "profile_rel_l2_sd,profile_max_rel_mean,particle_rel_l2_mean\n";
  std::printf("\n%8s %10s %10s %10s %14s %14s %14s\n", "RW^i", "time [s]", "x exact", "steps/walk",
              "profile L2", "(sd)", "profile max");
  std::vector<std::vector<double>> keep_profiles;  // seed 1 at RW = 1, 25, 1000
  for (int rw : rws) {
    double tsum = 0, tmin = HUGE_VAL, e_sum = 0, e_sq = 0, m_sum = 0, pe_sum = 0;
    std::uint64_t steps = 0;
    for (int s = 1; s <= seeds; ++s) {
      RandomWalkResult mc;
      const double t = time_it([&] {
        mc = random_walk_monte_carlo(net, g, MonteCarloOptions{.walks_per_source = rw, .seed = static_cast<std::uint64_t>(s)});
      });
      tsum += t;
      tmin = std::min(tmin, t);
      steps = mc.steps_taken;
      const auto p = base_stress_profile(net, mc.boundary_load, coords, bo);
      const double e = rel_l2(p.value, p_exact.value);
      e_sum += e;
      e_sq += e * e;
      m_sum += max_rel(p.value, p_exact.value);
      pe_sum += rel_l2(mc.boundary_load, ex.boundary_load);
      if (s == 1 && (rw == 1 || rw == 25 || rw == 1000)) keep_profiles.push_back(p.value);
    }
    const double n = seeds, e_mean = e_sum / n;
    const double e_sd = seeds > 1 ? std::sqrt(std::max(0.0, (e_sq - n * e_mean * e_mean) / (n - 1))) : 0.0;
    const double spw = static_cast<double>(steps) / (static_cast<double>(rw) * particles);
    std::printf("%8d %10.4f %10.1f %10.1f %14.4e %14.2e %14.4e\n", rw, tsum / n, tsum / n / t_exact, spw,
                e_mean, e_sd, m_sum / n);
    csv << rw << ',' << seeds << ',' << tsum / n << ',' << tmin << ',' << spw << ',' << e_mean << ','
        << e_sd << ',' << m_sum / n << ',' << pe_sum / n << '\n';
  }
  csv << "0," << 1 << ',' << t_exact << ',' << t_exact << ",0,0,0,0,0\n";  // RW^i = 0: the exact sweep
  std::printf("exact sweep: %.5f s (error 0 by definition); graph build %.4f s\n", t_exact, t_graph);

  return keep_profiles;
}

/// The continuum (drift-diffusion) limit on the same pile, printed; with the profiles of
/// the exact sweep and of the kept Monte Carlo runs in random_walk_profiles.csv and the
/// continuum's in random_walk_continuum.csv.
void continuum_and_profiles(const Reference& ref, const std::vector<std::vector<double>>& keep_profiles,
                            const std::string& out) {
  const auto& net = ref.net;
  const auto& g = ref.g;
  const auto& ex = ref.ex;
  const auto& coords = ref.coords;
  const auto& p_exact = ref.p_exact;
  const double tw = net.total_weight();
  // Continuum limit on the same pile (cell = layer = d_p, van Leer).
  ContinuumOptions<2> co;
  const auto cmp = compare_continuum_with_rw(net, g, ex, co);
  std::printf("continuum: TV distance to the exact RW base profile %.4f (unsmoothed %.4f); mean x "
              "%.2f vs %.2f d_p, sd %.2f vs %.2f d_p; %zu depth steps, max dt/limit %.2f, balance %.1e\n",
              cmp.distance, cmp.distance_unsmoothed, cmp.mean_continuum[0] / k_paper_diameter,
              cmp.mean_rw[0] / k_paper_diameter, std::sqrt(cmp.variance_continuum) / k_paper_diameter,
              std::sqrt(cmp.variance_rw) / k_paper_diameter, cmp.solution.steps,
              cmp.solution.max_step_ratio, cmp.solution.balance() / tw);
  const auto smooth = box_smooth(cmp.solution.grid, cmp.solution.base, co.smoothing);

  {
    std::ofstream pc(out + "/random_walk_profiles.csv");
    pc << "# base stress sigma/T_W [1/m] at base particles (x in d_p); RW Monte Carlo seed 1\n";
    pc << "x_dp,exact,mc_rw1,mc_rw25,mc_rw1000\n";
    for (std::size_t k = 0; k < coords.size(); ++k) {
      pc << coords[k] / k_paper_diameter << ',' << p_exact.value[k];
      for (const auto& v : keep_profiles) pc << ',' << v[k];
      pc << '\n';
    }
    std::ofstream cc(out + "/random_walk_continuum.csv");
    cc << "# continuum (drift-diffusion) base stress sigma/T_W [1/m], 7-cell box average, cell centres\n";
    cc << "x_dp,continuum\n";
    for (std::size_t c = 0; c < smooth.size(); ++c)
      cc << cmp.solution.grid.centre(c)[0] / k_paper_diameter << ','
         << smooth[c] / cmp.solution.grid.cell / tw << '\n';
  }

}

/// The central dip over an ensemble of piles (exact RW), with its jackknife error.
void ensemble_dip(int particles, int ensemble, const std::vector<double>& coords, const BaseStressOptions<2>& bo) {
  if (ensemble >= 2) {
    EnsembleProfile ens(coords);
    const double t_ens = time_it([&] {
      for (int s = 1; s <= ensemble; ++s) {
        const auto pile = make_pile(particles, static_cast<std::uint64_t>(100 + s));
        const auto r = random_walk_exact(pile);
        ens.add(base_stress_profile(pile, r.boundary_load, coords, bo));
      }
    });
    const auto dip = central_dip(ens);
    std::printf("central dip over %zu piles (exact RW): %.4f +- %.4f (significance %.1f); centre %.2f, "
                "peak %.2f at x = %.1f d_p (values sigma/T_W in 1/m); %.2f s\n",
                dip.realizations, dip.dip, dip.standard_error, dip.significance(), dip.centre_value,
                dip.peak_value, dip.peak_coord / k_paper_diameter, t_ens);
  }
}

}  // namespace

static int main_body(int argc, char** argv) {
  int particles = 3000, seeds = 5, ensemble = 20;
  std::string out = ".";
  if (!parse_args(argc, argv, particles, seeds, ensemble, out)) return 0;
  program::prepare_output_dir("--out", out);

  // The network: one function, so a DEM pile can replace it.
  ContactNetwork<2> net;
  const double t_pile = time_it([&] { net = make_pile(particles, 1); });
  const double tw = net.total_weight();
  double top = 0;
  for (std::size_t i = 0; i < net.size(); ++i)
    if (net.role[i] == Role::bulk) top = std::max(top, net.position[i].y() + net.radius[i]);
  std::printf("pile: %d disks (+ %zu base), %zu contacts, height %.1f d_p, built in %.3f s\n",
              particles, net.size() - static_cast<std::size_t>(particles), net.contacts.size(),
              top / k_paper_diameter, t_pile);

  BaseStressOptions<2> bo;
  bo.axis = Lateral<2>(0.0);  // the source's centre
  const auto coords = base_profile_coords(net, bo);

  // Exact sweep: graph build and sweep, best of 20.
  std::optional<DownwardGraph<2>> graph;
  const double t_graph = time_it([&] { graph.emplace(net); });
  const auto& g = *graph;
  RandomWalkResult ex;
  double t_exact = HUGE_VAL;
  for (int r = 0; r < 20; ++r) t_exact = std::min(t_exact, time_it([&] { ex = random_walk_exact(net, g); }));
  const auto p_exact = base_stress_profile(net, ex.boundary_load, coords, bo);
  std::uint64_t exact_visits = 0;  // steps the sweep takes: one per graph edge
  for (std::size_t i = 0; i < net.size(); ++i) exact_visits += g.steps(i).size();
  std::printf("graph build %.4f s; exact sweep %.5f s (%llu edges), balance %.1e of T_W\n", t_graph,
              t_exact, static_cast<unsigned long long>(exact_visits), ex.balance() / tw);

  const Reference ref{net, g, ex, coords, bo, p_exact, t_exact, t_graph};
  const auto keep_profiles = monte_carlo_table(ref, particles, seeds, out);

  // Threads: 1 vs 2 give the same bits (the machine is shared, so the speed-up is indicative).
  {
    RandomWalkResult a, b;
    const double t1 = time_it([&] { a = random_walk_monte_carlo(net, g, MonteCarloOptions{.walks_per_source = 250, .seed = 9, .threads = 1}); });
    const double t2 = time_it([&] { b = random_walk_monte_carlo(net, g, MonteCarloOptions{.walks_per_source = 250, .seed = 9, .threads = 2}); });
    const bool same = a.boundary_load == b.boundary_load && a.contact_load == b.contact_load;
    std::printf("\nRW^i = 250: 1 thread %.3f s, 2 threads %.3f s (x%.2f); identical bits: %s\n", t1, t2,
                t1 / t2, same ? "yes" : "NO");
  }

  continuum_and_profiles(ref, keep_profiles, out);
  ensemble_dip(particles, ensemble, coords, bo);
  std::printf("\nwrote %s/random_walk_convergence.csv, random_walk_profiles.csv, random_walk_continuum.csv\n",
              out.c_str());
  return 0;
}

// Every exception (bad arguments included) as one line on stderr and exit status 1.
int main(int argc, char** argv) {
  return program::guard("random_walk_convergence", [&] { return main_body(argc, argv); });
}
