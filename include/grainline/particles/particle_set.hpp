#pragma once
// Particles as a structure of arrays: the step loop streams through positions, velocities
// and forces, so each lives in its own contiguous array.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline {

/// Mass and inertia convention of 2D particles. The paper (and LAMMPS by default) puts
/// spheres in a plane: sphere mass 4/3 pi r^3 rho and I = 2/5 m r^2. The other convention
/// is a disc of unit thickness (mass pi r^2 rho t, I = 1/2 m r^2). 3D is always spheres.
enum class Shape2D : std::uint8_t { sphere, disc };

template <int D>
class ParticleSet {
 public:
  using SpinT = Spin<D>;

  std::vector<Vec<D>> x;       // position, m
  std::vector<Vec<D>> v;       // velocity, m/s
  std::vector<SpinT> w;        // angular velocity, rad/s
  std::vector<Vec<D>> f;       // force, N
  std::vector<SpinT> torque;   // torque, N m
  std::vector<double> radius;  // m
  std::vector<double> mass;    // kg
  std::vector<double> inv_mass;     // 1/kg; 0 for fixed particles (infinitely heavy)
  std::vector<double> inv_inertia;  // 1/(kg m^2); 0 for fixed particles
  std::vector<Role> role;
  std::vector<std::uint64_t> id;      // insertion order, unique, never reused
  std::vector<double> insert_time;    // simulated time of insertion, s

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  bool is_fixed(std::size_t i) const { return inv_mass[i] == 0.0; }

  /// Inertia factor c in I = c m r^2: 2/5 for spheres (also the paper's 2D), 1/2 for discs.
  static double inertia_factor(Shape2D shape) {
    return (D == 2 && shape == Shape2D::disc) ? 0.5 : 0.4;
  }

  /// Appends one particle. Bulk particles move; base and wall particles are fixed
  /// (they enter every contact as infinitely heavy, as LAMMPS `fix freeze` does).
  std::size_t add(const Vec<D>& pos, double r, double m, Role ro, std::uint64_t identifier,
                  double time, const Vec<D>& vel = Vec<D>::Zero(),
                  double inertia_fac = 0.4) {
    require(std::isfinite(r) && r > 0, "particle radius ", r, " must be finite and > 0");
    require(std::isfinite(m) && m > 0, "particle mass ", m, " must be finite and > 0");
    require(all_finite<D>(pos), "particle position must be finite");
    require(all_finite<D>(vel), "particle velocity must be finite");
    const bool fixed = is_boundary(ro);
    x.push_back(pos);
    v.push_back(fixed ? Vec<D>::Zero() : vel);
    w.push_back(DimTraits<D>::zero_spin());
    f.push_back(Vec<D>::Zero());
    torque.push_back(DimTraits<D>::zero_spin());
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(fixed ? 0.0 : 1.0 / m);
    inv_inertia.push_back(fixed ? 0.0 : 1.0 / (inertia_fac * m * r * r));
    role.push_back(ro);
    id.push_back(identifier);
    insert_time.push_back(time);
    return x.size() - 1;
  }

  /// Calls f(name, array) for every per-particle array, in one fixed order: the one list
  /// of the fields, used to reorder, save and load them (add a field here and nowhere else).
  template <class Visit>
  void for_each_array(Visit&& visit) {
    visit("x", x), visit("v", v), visit("w", w), visit("f", f), visit("torque", torque), visit("radius", radius),
        visit("mass", mass), visit("inv_mass", inv_mass), visit("inv_inertia", inv_inertia), visit("role", role),
        visit("id", id), visit("insert_time", insert_time);
  }
  template <class Visit>
  void for_each_array(Visit&& visit) const {
    const_cast<ParticleSet*>(this)->for_each_array(
        [&](const char* name, auto& a) { visit(name, std::as_const(a)); });
  }

  /// Whether every array has size() entries.
  bool for_each_array_sizes_match() const {
    bool ok = true;
    for_each_array([&](const char*, const auto& a) { ok = ok && a.size() == size(); });
    return ok;
  }

  /// Keeps particle old_index[k] at position k, for all k (a permutation or a subset).
  void reorder(const std::vector<std::uint32_t>& old_index) {
    for_each_array([&](const char*, auto& a) { gather(a, old_index); });
  }

  double kinetic_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      if (inv_mass[i] == 0.0) continue;
      e += 0.5 * mass[i] * v[i].squaredNorm();
      e += 0.5 * DimTraits<D>::spin_norm2(w[i]) / inv_inertia[i];
    }
    return e;
  }

  std::size_t count(Role r) const {
    return static_cast<std::size_t>(std::count(role.begin(), role.end(), r));
  }

 private:
  template <class T, class A>
  static void gather(std::vector<T, A>& a, const std::vector<std::uint32_t>& idx) {
    std::vector<T, A> out;
    out.reserve(idx.size());
    for (auto k : idx) out.push_back(a[k]);
    a.swap(out);
  }
};

}  // namespace grainline
