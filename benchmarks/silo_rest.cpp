// Where the kinetic energy of a silo that does not come to rest sits (docs/deposition.md,
// "Other scenes"): pours a small 3D silo (6 x 6 d_p, fill 6 d_p, seed 1) with smooth
// frictionless or smooth frictional walls to rest or to the time limit, then prints the
// translational and rotational kinetic energy and the ten most energetic grains with their
// spin, speed and contacts (walls among them).
//
//   silo_rest [frictionless|frictional] [time limit, s (8)]
#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "grainline/grainline.hpp"

using namespace grainline;

int main(int argc, char** argv) {
  const std::string walls = argc > 1 ? argv[1] : "frictionless";
  if (walls != "frictionless" && walls != "frictional") {
    std::fprintf(stderr, "usage: silo_rest [frictionless|frictional] [time limit, s]\n");
    return 2;
  }
  deposition::SiloConfig c;
  c.walls = walls == "frictional" ? deposition::SiloWalls::smooth_frictional : deposition::SiloWalls::smooth_frictionless;
  c.width = 6;
  c.depth = 6;
  c.fill_height = 6;
  c.seed = 1;
  auto dep = deposition::make_silo_3d(c);
  deposition::PourOptions po;
  po.time_limit = argc > 2 ? std::stod(argv[2]) : 8.0;
  const auto r = deposition::pour_and_settle(dep.sim, dep.inserter, po);
  const auto& p = dep.sim.particles();
  double translational = 0, rotational = 0;
  std::vector<std::pair<double, std::size_t>> by_energy;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.inv_mass[i] == 0) continue;
    const double t = 0.5 * p.mass[i] * p.v[i].squaredNorm();
    const double s = 0.5 * p.w[i].squaredNorm() / p.inv_inertia[i];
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
  std::printf("%s walls: t = %.2f s (%s), %llu steps; kinetic energy translational %.3e J, rotational %.3e J, "
              "%zu grains\n", walls.c_str(), r.sim_time, to_string(r.reason),
              static_cast<unsigned long long>(r.steps), translational, rotational, by_energy.size());
  for (std::size_t k = 0; k < std::min<std::size_t>(10, by_energy.size()); ++k) {
    const auto [e, i] = by_energy[k];
    std::printf("  %.2e J  x (%+.4f, %+.4f, %+.4f) m  |v| %.2e m/s  |w| %.2e rad/s  rotational %3.0f %%  "
                "contacts %d (walls %d)\n", e, p.x[i][0], p.x[i][1], p.x[i][2], p.v[i].norm(), p.w[i].norm(),
                100 * 0.5 * p.w[i].squaredNorm() / p.inv_inertia[i] / e, contacts[i], wall_contacts[i]);
  }
  return 0;
}
