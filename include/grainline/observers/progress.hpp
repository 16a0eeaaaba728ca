#pragma once
// Ready-made observers for Simulation::add_observer.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>

namespace grainline {

/// A progress line every `every_seconds` of wall time (checked whenever the observer is
/// called): step, simulated time, particles (and how many left the domain), contacts,
/// kinetic energy per mobile particle, and throughput since the last line.
///   sim.add_observer(1000, progress_reporter<decltype(sim)>());
template <class Sim>
typename Sim::Observer progress_reporter(std::FILE* out = stderr, double every_seconds = 10.0) {
  struct Last {
    std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
    std::uint64_t step = 0;
    bool first = true;
  };
  auto last = std::make_shared<Last>();
  return [out, every_seconds, last](const Sim& sim) {
    const auto now = std::chrono::steady_clock::now();
    if (last->first) {
      last->first = false;
      last->step = sim.step();
      last->wall = now;
      return;
    }
    const double dt = std::chrono::duration<double>(now - last->wall).count();
    if (dt < every_seconds) return;
    const auto n = sim.particles().size();
    const auto mobile = sim.mobile_count();
    const double rate = static_cast<double>(sim.step() - last->step) * static_cast<double>(n) / dt;
    std::fprintf(out, "step %llu  t = %.4f s  particles %zu (%llu left the domain)  contacts %zu  KE/particle %.3g J  %.3g particle-steps/s\n",
                 static_cast<unsigned long long>(sim.step()), sim.time(), n,
                 static_cast<unsigned long long>(sim.removed().total), sim.contact_count(),
                 mobile ? sim.kinetic_energy() / static_cast<double>(mobile) : 0.0, rate);
    std::fflush(out);
    last->wall = now;
    last->step = sim.step();
  };
}

}  // namespace grainline
