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

/// 3D: what a particle's contacts add up to in one force pass (engine/batch_x86.hpp), force
/// and torque in one 64-byte row (fx, fy, fz, 0, tx, ty, tz, 0), so that a contact's share
/// is two vector read-modify-writes per particle instead of four three-lane ones. The drift
/// pass resets the rows, and the pass copies them to the particles' forces after the
/// contacts. (In 2D, where a contact's share was one vector and one scalar update, the rows
/// made the settled pile 3 % slower: not used there.)
struct alignas(64) Accumulator {
  double f[4];
  double t[4];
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
