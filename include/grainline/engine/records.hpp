#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// What the force loop reads of a particle, in two packed records refreshed in the drift
// pass (the ParticleSet's arrays stay the public state): where it is (x, r: all the
// contact search reads, 32 bytes, two per cache line) and how it moves (v and r w, the rim
// speed, which is what a contact adds up; read only for pairs in contact). And the name of
// one contact of a force pass.
#include <cstdint>
#include <vector>

#include "grainline/core/vec.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline::engine {

template <int D>
struct alignas(32) Where {
  Vec<D> x;
  double r;
};

template <int D>
struct Motion {
  Vec<D> v;
  Spin<D> rw;  // radius x angular velocity
};

/// A pair contact of a force pass: particles i < j and the pair's index q in the list.
struct ContactSlot {
  std::uint32_t i, j, q;
};

/// Both records of every particle, from the ParticleSet.
template <int D>
void pack_records(const ParticleSet<D>& p, std::vector<Where<D>>& where, std::vector<Motion<D>>& motion) {
  where.resize(p.size());
  motion.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    where[i] = {p.x[i], p.radius[i]};
    motion[i] = {p.v[i], p.radius[i] * p.w[i]};
  }
}

}  // namespace grainline::engine
