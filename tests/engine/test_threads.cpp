// Threads inside one run give the same bits as one thread.
#include <doctest/doctest.h>

#include "../support/scenes.hpp"

using namespace grainline;

TEST_CASE_TEMPLATE("threads: 1, 2 and 3 threads give bit-identical trajectories", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // Contacts are evaluated in parallel but added to the particles in one fixed order, so
  // the thread count cannot change a single bit (OpenMP builds; without OpenMP the runs
  // are serial and trivially equal).
  auto run = [](int threads) {
    const auto p = contact::ContactParams::paper_default();
    SimulationOptions<D> o;
    o.threads = threads;
    Simulation<D> sim(contact::HookeHistory(p), 5e-6, o);
    const int n = D == 2 ? 14 : 6;
    test::box_walls(sim, n * 1.3 * 0.01, p);
    test::lattice_gas(sim, n, 0.01, 21);
    sim.run(8000);
    return sim.particles().x;
  };
  const auto a = run(1);
  CHECK(run(2) == a);
  CHECK(run(3) == a);
}
