// Studies 5 and 6 of docs/speed-accuracy.md: neighbour search and threads. Time per step
// of a dense, moving packing (grains of 0.96-1 d_p on a square / cubic lattice of spacing
// d_p, random velocities up to 0.2 m/s, settling under gravity onto a floor inside plane
// walls; paper default contact set, dt = t_c/50; inserted in a
// random order so that the spatial sort has work to do), in 2D and 3D:
//   scaling - cell list and k-d tree, N = 1 000 .. 10 000 (quick) or .. 50 000 (full);
//             O(N) means the time per particle-step stays flat;
//   skin    - skin 0.025 .. 0.4 d_p at one N, both methods (pairs checked vs rebuilds);
//   sort    - sort every 0 (never), 1, 10, 50 rebuilds (the first sort comes after that many);
//   threads - one run with 1 and 2 threads, and two independent runs one after the other
//             or side by side (deposition::run_ensemble), total particle-steps per second.
//   study_neighbor [--quick|--full] [--out DIR]
// Writes DIR/neighbor.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "grainline/deposition/ensemble.hpp"
#include "grainline/simulation.hpp"
#include "support/study_common.hpp"

using namespace grainline;

namespace {

struct Config {
  int dim = 2;
  int particles = 1000;
  NeighborMethod method = NeighborMethod::cell_list;
  double skin_dp = 0.1;
  std::uint32_t sort_every = 50;
  int threads = 1;
};

struct Timing {
  double wall_s = 0;          // of the timed steps
  std::uint64_t steps = 0, rebuilds = 0;
  double pairs_per_particle = 0, contacts_per_particle = 0;
  std::size_t particles = 0;
};

template <int D>
Timing time_run(const Config& c, int warmup, int steps, std::uint64_t seed = 1) {
  const double d = k_paper_diameter, a = d;
  const auto params = contact::ContactParams::paper_default();
  const int per_axis = D == 2 ? static_cast<int>(std::ceil(std::sqrt(2.0 * c.particles)))  // 2D: twice as wide as high
                              : static_cast<int>(std::ceil(std::cbrt(c.particles)));
  const double L = per_axis * a;
  SimulationOptions<D> o;
  o.skin = c.skin_dp * d;
  o.neighbor = c.method;
  o.sort_every_rebuilds = c.sort_every;
  o.threads = c.threads;
  Vec<D> lo = Vec<D>::Constant(-d), hi = Vec<D>::Constant(L + d);
  hi[D - 1] = 2 * L + d;
  o.domain = Domain<D>::box(lo, hi);
  const double m = sphere_mass(0.5 * d, o.density);
  Simulation<D> sim(contact::HookeHistory(params), contact::hooke_collision_time(params.kn, params.gamma_n, 0.5 * m) / 50, o);
  for (int k = 0; k < D; ++k) {
    auto w0 = PlaneWall<D>::side(k, 0.0, +1, params);
    if (k == D - 1) w0.role = Role::base;
    sim.add_wall(w0);
    if (k != D - 1) sim.add_wall(PlaneWall<D>::side(k, L, -1, params));
  }
  // Lattice sites in a random order (a fresh insertion order is not spatially sorted).
  std::vector<int> order(static_cast<std::size_t>(c.particles));
  std::iota(order.begin(), order.end(), 0);
  Rng rng(seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  for (int s : order) {
    Vec<D> x, v;
    int r = s;
    for (int k = 0; k < D; ++k) {
      const int n_k = (D == 2 && k == 0) ? per_axis : (k == D - 1 ? c.particles : per_axis);
      x[k] = ((r % n_k) + 0.5) * a;
      r /= n_k;
      v[k] = 0.2 * (2 * rng.uniform() - 1);
    }
    sim.add_particle(x, d * (0.48 + 0.02 * rng.uniform()), Role::bulk, v);
  }
  sim.run(static_cast<std::uint64_t>(warmup));
  const auto r0 = sim.rebuild_count();
  Timing t;
  t.wall_s = bench::time_it([&] { sim.run(static_cast<std::uint64_t>(steps)); });
  t.steps = static_cast<std::uint64_t>(steps);
  t.rebuilds = sim.rebuild_count() - r0;
  t.particles = sim.particles().size();
  t.pairs_per_particle = static_cast<double>(sim.pair_list_size()) / static_cast<double>(t.particles);
  t.contacts_per_particle = static_cast<double>(sim.contact_count()) / static_cast<double>(t.particles);
  return t;
}

Timing time_config(const Config& c, int warmup, int steps) {
  return c.dim == 2 ? time_run<2>(c, warmup, steps) : time_run<3>(c, warmup, steps);
}

}  // namespace

int main(int argc, char** argv) {
  const auto a = bench::parse_study_args(argc, argv);
  const int warmup = a.full ? 1000 : 300, steps = a.full ? 3000 : 1000;
  const std::vector<int> sizes = a.full ? std::vector<int>{1000, 3000, 10000, 30000, 50000}
                                        : std::vector<int>{1000, 3000, 10000};
  const int mid = a.full ? 30000 : 10000;
  try {
    auto csv = bench::open_csv(a, "neighbor.csv",
                               "study_neighbor: dense lattice settling in a box of plane walls, paper default set, "
                               "dt = t_c/50, " + std::to_string(warmup) + " warm-up + " + std::to_string(steps) +
                                   " timed steps");
    csv << "part,dim,particles,method,skin_dp,sort_every,threads,runs,steps,wall_s,ns_per_particle_step,"
           "particle_steps_per_s,rebuilds,pairs_per_particle,contacts_per_particle\n";
    auto row = [&](const char* part, const Config& c, int runs, const Timing& t, double wall) {
      const double ps = static_cast<double>(t.particles) * static_cast<double>(t.steps) * runs;
      csv << part << ',' << c.dim << ',' << t.particles << ',' << to_string(c.method) << ',' << c.skin_dp << ','
          << c.sort_every << ',' << c.threads << ',' << runs << ',' << t.steps << ',' << wall << ',' << 1e9 * wall / ps
          << ',' << ps / wall << ',' << t.rebuilds << ',' << t.pairs_per_particle << ',' << t.contacts_per_particle
          << '\n';
      std::printf("%-8s %dD N=%6zu %-9s skin %.3f sort %3u thr %d runs %d: %7.1f ns/particle-step, %3llu rebuilds, "
                  "%.2f pairs/particle\n",
                  part, c.dim, t.particles, to_string(c.method), c.skin_dp, c.sort_every, c.threads, runs,
                  1e9 * wall / ps, static_cast<unsigned long long>(t.rebuilds), t.pairs_per_particle);
      std::fflush(stdout);
    };
    for (int dim : {2, 3})
      for (int n : sizes)
        for (auto m : {NeighborMethod::cell_list, NeighborMethod::kd_tree}) {
          const Config c{dim, n, m};
          const auto t = time_config(c, warmup, steps);
          row("scaling", c, 1, t, t.wall_s);
        }
    for (int dim : {2, 3})
      for (double skin : {0.025, 0.05, 0.1, 0.2, 0.4})
        for (auto m : {NeighborMethod::cell_list, NeighborMethod::kd_tree}) {
          const Config c{dim, mid, m, skin};
          const auto t = time_config(c, warmup, steps);
          row("skin", c, 1, t, t.wall_s);
        }
    for (int dim : {2, 3})
      for (std::uint32_t sort : {0u, 1u, 10u, 50u}) {
        const Config c{dim, mid, NeighborMethod::cell_list, 0.1, sort};
        const auto t = time_config(c, warmup, steps);
        row("sort", c, 1, t, t.wall_s);
      }
    for (int dim : {2, 3}) {
      for (int threads : {1, 2}) {
        const Config c{dim, mid, NeighborMethod::cell_list, 0.1, 50, threads};
        const auto t = time_config(c, warmup, steps);
        row("threads", c, 1, t, t.wall_s);
      }
      // Two independent runs (different seeds), one after the other, then side by side.
      const Config c{dim, mid, NeighborMethod::cell_list};
      for (unsigned pool : {1u, 2u}) {
        deposition::EnsembleOptions eo;
        eo.threads = pool;
        std::vector<Timing> ts;
        const double wall = bench::time_it([&] {
          ts = deposition::run_ensemble(2, [&](std::size_t, std::uint64_t seed) {
            return c.dim == 2 ? time_run<2>(c, warmup, steps, seed) : time_run<3>(c, warmup, steps, seed);
          }, eo);
        });
        // Wall of the timed steps only is not separable when runs overlap: count each run's
        // steps over the longer of the timed windows (side by side) or their sum (one after the other).
        const double timed = pool == 1 ? ts[0].wall_s + ts[1].wall_s : std::max(ts[0].wall_s, ts[1].wall_s);
        (void)wall;
        row(pool == 1 ? "ensemble-serial" : "ensemble-parallel", c, 2, ts[0], timed);
      }
    }
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::printf("\nwrote %s/neighbor.csv\n", a.out.c_str());
  return 0;
}
