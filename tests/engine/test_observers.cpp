// Observers: called on the global step count; the progress reporter prints its line.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>

#include "grainline/observers.hpp"
#include "grainline/simulation.hpp"

using namespace grainline;

TEST_CASE("observers: called every k steps of the global step count, across run() calls") {
  Simulation<2> sim(contact::HookeHistory{}, 5e-6);
  sim.add_particle(Vec2(0, 0), 0.005);
  std::vector<std::uint64_t> seen;
  sim.add_observer(7, [&](const Simulation<2>& s) { seen.push_back(s.step()); });
  sim.run(10);
  sim.run(11);
  CHECK(seen == std::vector<std::uint64_t>{7, 14, 21});
}

TEST_CASE("progress_reporter: prints step, time, particles, contacts, energy and throughput") {
  Simulation<2> sim(contact::HookeHistory{}, 5e-6);
  sim.add_particle(Vec2(0, 0), 0.005);
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  sim.add_observer(100, progress_reporter<Simulation<2>>(f, 0.0));
  sim.run(300);
  std::rewind(f);
  char buf[512] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const std::string s(buf, n);
  CHECK(s.find("step 200") != std::string::npos);
  CHECK(s.find("particles 1") != std::string::npos);
  CHECK(s.find("particle-steps/s") != std::string::npos);
}
