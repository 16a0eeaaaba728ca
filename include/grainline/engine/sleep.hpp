#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// Skipping settled work (SleepOptions, off by default): who is asleep, who moves, how long
// each has been quiet, and the force each contact between two still particles had, which
// the force pass reuses instead of evaluating it. The rules are those of SleepOptions:
// a mobile particle quiet for quiet_time, with quiet partners and near balance, sleeps;
// a sleeper wakes when a partner moves or its net force exceeds wake_force m g.
#include <cmath>
#include <cstdint>
#include <vector>

#include "grainline/engine/options.hpp"
#include "grainline/engine/records.hpp"
#include "grainline/io/binary.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline::engine {

template <int D>
class SleepTracker {
 public:
  // Per particle.
  std::vector<std::uint8_t> asleep, moving;
  std::vector<std::uint32_t> quiet;  // steps quiet in a row
  // Per pair: the force (and n x F_t) of a contact between two still particles, and
  // whether it is valid.
  std::vector<Vec<D>> frozen_f;
  std::vector<Spin<D>> frozen_t;
  std::vector<std::uint8_t> frozen_ok;
  // The contacts whose force was reused at the last force pass.
  std::vector<ContactSlot> frozen_contacts;
  std::size_t frozen_used = 0;

  void add_particle() {
    asleep.push_back(0);
    quiet.push_back(0);
    moving.push_back(1);
  }
  /// Keeps particle keep[k] at position k (a permutation or a subset).
  void reorder(const std::vector<std::uint32_t>& keep) {
    gather(asleep, keep);
    gather(moving, keep);
    gather(quiet, keep);
  }
  /// The pair list changed: no stored force is valid any more.
  void forget_forces(std::size_t pairs) { frozen_ok.assign(pairs, 0); }
  /// Sized for a force pass over `pairs` pairs.
  void prepare(std::size_t pairs, bool frictional) {
    frozen_used = 0;
    frozen_f.resize(pairs, Vec<D>::Zero());  // (zeros: a checkpoint writes them all)
    if (frictional) frozen_t.resize(pairs, DimTraits<D>::zero_spin());
    frozen_ok.resize(pairs, 0);
  }
  void note_frozen(const ContactSlot& c) {
    if (frozen_contacts.size() <= frozen_used) frozen_contacts.resize(frozen_used + 1024);
    frozen_contacts[frozen_used++] = c;
  }

  /// Still: asleep or fixed (its contacts with another still particle keep their force).
  bool still(std::size_t i, const ParticleSet<D>& p) const { return asleep[i] != 0 || p.inv_mass[i] == 0.0; }
  std::size_t asleep_count() const {
    std::size_t n = 0;
    for (auto a : asleep) n += a;
    return n;
  }

  /// Before the kick: a sleeper whose net force grew, or that touches a moving particle,
  /// wakes; the others keep zero force (and zero velocity), i.e. they stay where they are.
  /// `evaluated(f)` calls f(ContactSlot) for every contact evaluated in the force pass.
  template <class Evaluated>
  void hold(ParticleSet<D>& p, const SleepOptions& o, double g, Evaluated&& evaluated) {
    evaluated([&](const ContactSlot& sl) {
      if (asleep[sl.i] && moving[sl.j]) wake(sl.i);
      if (asleep[sl.j] && moving[sl.i]) wake(sl.j);
    });
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!asleep[i]) continue;
      const double limit = o.wake_force * p.mass[i] * g;
      if (p.f[i].squaredNorm() > limit * limit) {
        wake(i);
        continue;
      }
      p.f[i].setZero();
      p.torque[i] = DimTraits<D>::zero_spin();
    }
  }

  /// After the kick: who is moving, who has been quiet long enough (with quiet partners).
  template <class Evaluated>
  void update(ParticleSet<D>& p, const SleepOptions& o, double dt, double g, Evaluated&& evaluated) {
    const std::size_t n = p.size();
    const double v2 = o.speed * o.speed;
    for (std::size_t i = 0; i < n; ++i) {
      if (p.inv_mass[i] == 0.0 || asleep[i]) {
        moving[i] = 0;
        continue;
      }
      const double r = p.radius[i];
      moving[i] = !(p.v[i].squaredNorm() < v2 && r * r * DimTraits<D>::spin_norm2(p.w[i]) < v2);
    }
    // A particle may sleep only if no contact partner moves, and a sleeper touching a
    // partner that moves now wakes now (so no sleeper is left touching a mover).
    blocked_.assign(n, 0);
    // (Frozen contacts too: one side may have woken since the force pass.)
    auto visit = [&](const ContactSlot& sl) {
      if (moving[sl.j]) {
        blocked_[sl.i] = 1;
        if (asleep[sl.i]) wake(sl.i);
      }
      if (moving[sl.i]) {
        blocked_[sl.j] = 1;
        if (asleep[sl.j]) wake(sl.j);
      }
    };
    evaluated(visit);
    for (std::size_t k = 0; k < frozen_used; ++k) visit(frozen_contacts[k]);
    const auto needed = static_cast<std::uint32_t>(std::ceil(o.quiet_time / dt));
    for (std::size_t i = 0; i < n; ++i) {
      if (p.inv_mass[i] == 0.0 || asleep[i]) continue;
      // Quiet means slow and near equilibrium: a slow particle can still be out of balance
      // (a stiff contact's slow mode has tiny velocities but large force swings).
      const double limit = o.wake_force * p.mass[i] * g;
      if (moving[i] || blocked_[i] || p.f[i].squaredNorm() > limit * limit) {
        quiet[i] = 0;
        continue;
      }
      if (++quiet[i] >= needed) {
        // Held still from now on: no velocity, and no force for the next half kick.
        asleep[i] = 1;
        p.v[i].setZero();
        p.w[i] = DimTraits<D>::zero_spin();
        p.f[i].setZero();
        p.torque[i] = DimTraits<D>::zero_spin();
      }
    }
  }

  // ---- checkpoints
  void save(io::BinaryWriter& w) const {
    auto vecs = [](io::BinaryWriter& b, const Vec<D>& v) { b.put<D>(v); };
    auto spin = [](io::BinaryWriter& b, const Spin<D>& s) {
      if constexpr (D == 2) b.put(s);
      else b.put<3>(s);
    };
    w.put_vector(asleep);
    w.put_vector(moving);
    w.put_vector(quiet);
    w.put_vector(frozen_ok);
    w.put_vector(frozen_f, vecs);
    w.put_vector(frozen_t, spin);
  }
  void load(io::BinaryReader& r, std::size_t particles, const std::string& path) {
    asleep = r.get_vector<std::uint8_t>();
    moving = r.get_vector<std::uint8_t>();
    quiet = r.get_vector<std::uint32_t>();
    frozen_ok = r.get_vector<std::uint8_t>();
    frozen_f = r.get_vector<Vec<D>>([](io::BinaryReader& b) { return b.get_vec<D>(); }, D * sizeof(double));
    frozen_t = r.get_vector<Spin<D>>(
        [](io::BinaryReader& b) {
          if constexpr (D == 2) return b.get<double>();
          else return b.get_vec<3>();
        },
        sizeof(double));
    require(asleep.size() == particles && moving.size() == particles && quiet.size() == particles,
            "checkpoint '", path, "' is inconsistent: sleep state does not match the particles");
    for (std::size_t i = 0; i < particles; ++i)
      require(asleep[i] <= 1 && moving[i] <= 1, "checkpoint '", path, "' is inconsistent: sleep flag of particle ",
              i, " is neither 0 nor 1");
    // (The per-pair arrays are resized to the pair list at the next force pass; only a
    // flagged force is ever read, so it must be finite.)
    for (std::size_t q = 0; q < frozen_ok.size(); ++q)
      require(frozen_ok[q] == 0 || (q < frozen_f.size() && all_finite<D>(frozen_f[q])), "checkpoint '", path,
              "' is inconsistent: stored sleep force ", q, " is missing or not finite");
  }

 private:
  void wake(std::size_t i) {
    asleep[i] = 0;
    quiet[i] = 0;
  }
  template <class T>
  static void gather(std::vector<T>& a, const std::vector<std::uint32_t>& keep) {
    std::vector<T> out;
    out.reserve(keep.size());
    for (auto k : keep) out.push_back(a[k]);
    a.swap(out);
  }
  std::vector<std::uint8_t> blocked_;  // scratch of update()
};

}  // namespace grainline::engine
