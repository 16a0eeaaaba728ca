// Where the kinetic energy of a silo that does not come to rest sits (docs/deposition.md,
// "Other scenes"): pours a small silo with smooth frictionless or smooth frictional walls to
// rest or to the time limit, then prints the translational and rotational kinetic energy and
// the ten most energetic grains with their spin, speed and contacts (walls among them).
//   3D: 6 x 6 d_p, fill 6 d_p;  2D: width 20 d_p, fill FILL d_p (default 80); seed 1.
//
//   silo_rest 3d|2d frictionless|frictional [time limit, s (8)] [2D fill, d_p (80)]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "grainline/grainline.hpp"

using namespace grainline;

namespace {

template <int D>
double spin_energy(const ParticleSet<D>& p, std::size_t i) {
  if constexpr (D == 2) return 0.5 * p.w[i] * p.w[i] / p.inv_inertia[i];
  else return 0.5 * p.w[i].squaredNorm() / p.inv_inertia[i];
}

template <int D>
double spin_rate(const ParticleSet<D>& p, std::size_t i) {
  if constexpr (D == 2) return std::abs(p.w[i]);
  else return p.w[i].norm();
}

template <int D, class Deposit>
void report(Deposit& dep, const std::string& walls, double time_limit) {
  deposition::PourOptions po;
  po.time_limit = time_limit;
  const auto r = deposition::pour_and_settle(dep.sim, dep.inserter, po);
  const auto& p = dep.sim.particles();
  double translational = 0, rotational = 0;
  std::vector<std::pair<double, std::size_t>> by_energy;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.inv_mass[i] == 0) continue;
    const double t = 0.5 * p.mass[i] * p.v[i].squaredNorm(), s = spin_energy(p, i);
    translational += t;
    rotational += s;
    by_energy.push_back({t + s, i});
  }
  std::sort(by_energy.rbegin(), by_energy.rend());
  const auto net = dep.sim.network();
  std::vector<int> contacts(p.size(), 0), wall_contacts(p.size(), 0);
  for (const auto& ct : net.contacts) {
    if (ct.overlap <= 0) continue;
    ++contacts[ct.a];
    if (ct.with_plane()) ++wall_contacts[ct.a];
    else ++contacts[ct.b];
  }
  std::printf("%dD, %s walls: t = %.2f s (%s), %llu steps; kinetic energy translational %.3e J, rotational %.3e J, "
              "%zu grains\n", D, walls.c_str(), r.sim_time, to_string(r.reason),
              static_cast<unsigned long long>(r.steps), translational, rotational, by_energy.size());
  for (std::size_t k = 0; k < std::min<std::size_t>(10, by_energy.size()); ++k) {
    const auto [e, i] = by_energy[k];
    std::printf("  %.2e J  x (%+.4f, %+.4f, %+.4f) m  |v| %.2e m/s  |w| %.2e rad/s  rotational %3.0f %%  "
                "contacts %d (walls %d)\n", e, p.x[i][0], p.x[i][1], D == 3 ? p.x[i][D - 1] : 0.0, p.v[i].norm(),
                spin_rate(p, i), 100 * spin_energy(p, i) / e, contacts[i], wall_contacts[i]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dim = argc > 1 ? argv[1] : "3d", walls = argc > 2 ? argv[2] : "frictionless";
  if ((dim != "2d" && dim != "3d") || (walls != "frictionless" && walls != "frictional")) {
    std::fprintf(stderr, "usage: silo_rest 3d|2d frictionless|frictional [time limit, s] [2D fill, d_p]\n");
    return 2;
  }
  deposition::SiloConfig c;
  c.walls = walls == "frictional" ? deposition::SiloWalls::smooth_frictional : deposition::SiloWalls::smooth_frictionless;
  c.seed = 1;
  const double limit = argc > 3 ? std::stod(argv[3]) : 8.0;
  if (dim == "3d") {
    c.width = 6;
    c.depth = 6;
    c.fill_height = 6;
    auto dep = deposition::make_silo_3d(c);
    report<3>(dep, walls, limit);
  } else {
    c.width = 20;
    c.fill_height = argc > 4 ? std::stod(argv[4]) : 80;
    auto dep = deposition::make_silo_2d(c);
    report<2>(dep, walls, limit);
  }
  return 0;
}
