#pragma once
// The per-particle contact vector R (SPEC §6, paper Fig. 1): the resultant of the unit
// contact normals of a particle that point *down*, i.e. towards the partners that support
// it. Its weighted variants give the force lines (weight F_n) and the random-walk lines
// (weight F_c^RW from the random-walk module).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::analysis {

/// One vector per particle of a network (indexed like `net.position`), plus the counts a
/// user needs to judge it: how many contacts were counted, and how many bulk particles
/// have nothing below them.
template <int D>
struct ParticleVectors {
  std::vector<Vec<D>> r;               // R_a
  std::vector<std::uint32_t> counted;  // number of counted (downward) contacts of a
  std::size_t bulk = 0;                // bulk particles in the network
  std::size_t bulk_unsupported = 0;    // bulk particles with no downward contact (R = 0)
  std::size_t bulk_zero = 0;           // bulk particles with R == 0 exactly: the unsupported
                                       // ones plus those whose counted weights are all 0
  std::size_t size() const { return r.size(); }
};

namespace detail {
// SPEC §6: a contact counts for a when n_ab . g > 0 (b supports a). A pair contact is seen
// from both sides: for a with n_ab, for b with n_ba = -n_ab. A plane contact counts for a
// alone, with its stored normal (from a towards the plane). `weight_of(c)` is the factor
// of contact c (the same for both sides).
template <int D, class WeightOf>
ParticleVectors<D> downward_resultants(const ContactNetwork<D>& net, WeightOf&& weight_of) {
  net.validate();
  const std::size_t n = net.size();
  ParticleVectors<D> out;
  out.r.assign(n, Vec<D>::Zero());
  out.counted.assign(n, 0);
  const Vec<D> g = net.gravity_direction;
  for (std::size_t c = 0; c < net.contacts.size(); ++c) {
    const auto& k = net.contacts[c];
    const double down = k.normal.dot(g);
    if (down > 0) {  // b (or the plane) is below a: supports a
      out.r[k.a] += weight_of(c) * k.normal;
      ++out.counted[k.a];
    } else if (down < 0 && !k.with_plane()) {  // a is below b: supports b
      out.r[k.b] -= weight_of(c) * k.normal;
      ++out.counted[k.b];
    }
    // down == 0: a horizontal contact supports neither side (strict inequality, SPEC §6).
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (net.role[i] != Role::bulk) continue;
    ++out.bulk;
    if (out.counted[i] == 0) ++out.bulk_unsupported;
    if (out.r[i].isZero(0.0)) ++out.bulk_zero;
  }
  return out;
}
}  // namespace detail

/// R_a = sum of n_ab over a's downward contacts: the vectors of the *contact lines*.
template <int D>
ParticleVectors<D> contact_vectors(const ContactNetwork<D>& net) {
  return detail::downward_resultants(net, [](std::size_t) { return 1.0; });
}

/// R_a = sum of F_n n_ab over a's downward contacts: the vectors of the *force lines*.
/// F_n is the contact's stored normal force (> 0 repulsive); a network whose contacts were
/// found geometrically without a force law has F_n = 0 and gives R = 0 everywhere.
template <int D>
ParticleVectors<D> force_vectors(const ContactNetwork<D>& net) {
  return detail::downward_resultants(net, [&](std::size_t c) { return net.contacts[c].fn; });
}

/// R_a = sum of w_c n_ab over a's downward contacts, with one weight per contact indexed
/// like `net.contacts` (the *random-walk lines* pass F_c^RW here).
template <int D>
ParticleVectors<D> weighted_contact_vectors(const ContactNetwork<D>& net,
                                            std::span<const double> weight) {
  require(weight.size() == net.contacts.size(), "weighted_contact_vectors: ", weight.size(),
          " weights given for ", net.contacts.size(),
          " contacts; pass one weight per entry of net.contacts, in the same order");
  for (std::size_t c = 0; c < weight.size(); ++c)
    require(std::isfinite(weight[c]), "weighted_contact_vectors: weight of contact ", c,
            " is not finite (", weight[c], ")");
  return detail::downward_resultants(net, [&](std::size_t c) { return weight[c]; });
}

}  // namespace grainline::analysis
