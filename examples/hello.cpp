// The README's program: pour one 2D pile, analyse it, print what the paper tabulates.
#include <grainline/grainline.hpp>

#include <cstdio>

#include "cli_args.hpp"  // --help, and every error as one line with exit status 1

using namespace grainline;

int pile();

int main(int argc, char** argv) {
  CLI::App app{"Pour one 2D pile of 1500 grains, analyse it, print what the paper tabulates (no options)"};
  return program::run(app, argc, argv, [] { return pile(); });
}

int pile() {
  // Scene (Supp. Note 2): 1500 grains, diameters uniform in [0.8, 1.2] d_p, poured from a
  // 10 x 50 d_p region 60 d_p above a rough base; LAMMPS gran/hooke/history, dt = t_c/50.
  deposition::PileConfig scene;
  scene.particles = 1500;
  auto pile = deposition::make_pile_2d(scene);
  deposition::pour_and_settle(pile.sim, pile.inserter);  // until KE < 1e-12 J per grain

  // Analysis (SPEC §6): contact network, R vectors, random walk, base stress.
  const auto net = pile.sim.network();
  const auto R = analysis::contact_vectors(net);     // contact directions that point down
  const auto rw = analysis::random_walk_exact(net);  // infinitely many walks, one sweep
  const auto dem = analysis::dem_boundary_load(net);
  const auto sigma_rw = analysis::base_stress_profile(net, std::span<const double>(rw.boundary_load));
  const auto sigma_dem = analysis::base_stress_profile(net, std::span<const double>(dem));
  const auto shape = analysis::pile_shape(net, pile.base_top);  // H_P, R_P, angle of repose

  std::printf("%zu grains at rest, %zu without a downward contact; H_P = %.1f d_p, R_P = %.1f d_p, %.1f deg\n",
              shape.bulk, R.bulk_unsupported, shape.height / scene.d, shape.radius / scene.d, shape.angle_deg);
  std::printf("base stress sampled at %zu base particles (DEM and RW); RW weight stranded: %.2f %%\n",
              sigma_dem.coord.size(), 100 * rw.stranded_weight() / rw.source_weight);
  (void)sigma_rw;
  return 0;
}
