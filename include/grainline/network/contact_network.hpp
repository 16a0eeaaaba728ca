#pragma once
// The one currency of the analysis (DESIGN.md): a static packing as particles and
// contacts. The engine produces it (Simulation::network()), LAMMPS dumps produce it
// (io/lammps_dump.hpp), and every analysis reads only this. It sits below both the
// engine and the analysis, so it includes nothing but core/.
#include <cmath>
#include <cstdint>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::network {

/// A flat, infinite wall of the packing (smooth silo walls, a flat floor).
template <int D>
struct NetworkPlane {
  Vec<D> point;   // a point on the plane
  Vec<D> normal;  // unit normal pointing into the packing
  double mu = 0;  // wall friction coefficient (0: frictionless)
  Role role = Role::wall;  // base for a floor, wall for a side wall
};

/// One contact, stored once. `b >= 0`: particle-particle contact between a and b.
/// `b < 0`: contact of particle a with plane number plane_index() = -1 - b.
template <int D>
struct NetworkContact {
  std::int32_t a = 0;
  std::int32_t b = 0;
  Vec<D> normal = Vec<D>::Zero();  // unit, from a's centre towards b (towards the plane)
  double overlap = 0;              // R_a + R_b - |x_ab|, m
  double fn = 0;                   // normal force on a, magnitude (> 0 repulsive), N
  Vec<D> ft = Vec<D>::Zero();      // tangential force on a, N

  bool with_plane() const { return b < 0; }
  int plane_index() const { return -1 - b; }
  /// Total contact force on a (the repulsive normal part acts along -normal).
  Vec<D> force_on_a() const { return -fn * normal + ft; }
  /// Total contact force on b (Newton's third law).
  Vec<D> force_on_b() const { return fn * normal - ft; }
  static constexpr std::int32_t plane_code(int k) { return -1 - k; }
};

template <int D>
struct ContactNetwork {
  static constexpr int dim = D;

  // Particles (structure of arrays, all of length size()).
  std::vector<Vec<D>> position;
  std::vector<double> radius;
  std::vector<double> weight;          // |m g|, N
  std::vector<Role> role;
  std::vector<std::uint64_t> order;    // insertion order (deposition id), for layering

  std::vector<NetworkContact<D>> contacts;
  std::vector<NetworkPlane<D>> planes;

  Vec<D> gravity_direction = -up<D>();  // unit ĝ, pointing down

  std::size_t size() const { return position.size(); }

  /// Throws grainline::Error naming the first inconsistency: array sizes, non-finite or
  /// non-positive radii, contact indices out of range, non-unit normals.
  void validate() const {
    const std::size_t n = position.size();
    require(radius.size() == n && weight.size() == n && role.size() == n && order.size() == n,
            "ContactNetwork: particle arrays differ in length (position ", n, ", radius ",
            radius.size(), ", weight ", weight.size(), ", role ", role.size(), ", order ",
            order.size(), ")");
    require(std::abs(gravity_direction.norm() - 1.0) < 1e-9,
            "ContactNetwork: gravity_direction must be a unit vector");
    for (std::size_t i = 0; i < n; ++i) {
      require(all_finite<D>(position[i]), "ContactNetwork: particle ", i,
              " has a non-finite position");
      require(std::isfinite(radius[i]) && radius[i] > 0, "ContactNetwork: particle ", i,
              " has radius ", radius[i], " (must be finite and > 0)");
      require(std::isfinite(weight[i]) && weight[i] >= 0, "ContactNetwork: particle ", i,
              " has weight ", weight[i], " (must be finite and >= 0)");
    }
    for (std::size_t c = 0; c < contacts.size(); ++c) {
      const auto& k = contacts[c];
      require(k.a >= 0 && static_cast<std::size_t>(k.a) < n, "ContactNetwork: contact ", c,
              " refers to particle ", k.a, " of ", n);
      if (k.with_plane())
        require(static_cast<std::size_t>(k.plane_index()) < planes.size(),
                "ContactNetwork: contact ", c, " refers to plane ", k.plane_index(), " of ",
                planes.size());
      else
        require(static_cast<std::size_t>(k.b) < n && k.b != k.a, "ContactNetwork: contact ",
                c, " refers to particle ", k.b, " of ", n);
      require(all_finite<D>(k.normal) && std::abs(k.normal.norm() - 1.0) < 1e-6,
              "ContactNetwork: contact ", c, " has a normal that is not a unit vector");
      require(std::isfinite(k.fn) && all_finite<D>(k.ft) && std::isfinite(k.overlap),
              "ContactNetwork: contact ", c, " has a non-finite force or overlap");
    }
  }

  double total_weight(Role only = Role::bulk) const {
    double w = 0;
    for (std::size_t i = 0; i < size(); ++i)
      if (role[i] == only) w += weight[i];
    return w;
  }
};

}  // namespace grainline::network

namespace grainline::analysis {
// The analysis names the network as its own input (analysis::ContactNetwork<D>, as before
// the network had a module of its own).
using network::ContactNetwork;
using network::NetworkContact;
using network::NetworkPlane;
}  // namespace grainline::analysis
