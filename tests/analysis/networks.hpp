#pragma once
// Hand-built contact networks with known random-walk answers, for the analysis tests.
// Geometry lives in the (lateral x, up) plane; in 3D the third coordinate is y = 0 unless
// a builder says otherwise. Normals are computed from the positions, as an engine would.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::test {

using analysis::ContactNetwork;
using analysis::NetworkContact;
using analysis::NetworkPlane;

/// Point with lateral coordinate x (and y in 3D) at height h.
template <int D>
Vec<D> at(double x, double h, double y = 0) {
  Vec<D> p = Vec<D>::Zero();
  p[0] = x;
  if constexpr (D == 3) p[1] = y;
  p[DimTraits<D>::up_axis] = h;
  return p;
}

template <int D>
int add_particle(ContactNetwork<D>& net, const Vec<D>& x, double weight, Role role = Role::bulk,
                 double radius = 0.5) {
  net.position.push_back(x);
  net.radius.push_back(radius);
  net.weight.push_back(weight);
  net.role.push_back(role);
  net.order.push_back(net.order.size());
  return static_cast<int>(net.size()) - 1;
}

/// Contact a-b with the normal from a's centre to b's; fn optional.
template <int D>
int connect(ContactNetwork<D>& net, int a, int b, double fn = 1.0) {
  NetworkContact<D> c;
  c.a = a;
  c.b = b;
  c.normal = (net.position[b] - net.position[a]).normalized();
  c.fn = fn;
  net.contacts.push_back(c);
  return static_cast<int>(net.contacts.size()) - 1;
}

/// Contact of particle a with plane k; the normal points from a towards the plane.
template <int D>
int touch_plane(ContactNetwork<D>& net, int a, int k, double fn = 1.0) {
  NetworkContact<D> c;
  c.a = a;
  c.b = NetworkContact<D>::plane_code(k);
  c.normal = -net.planes[k].normal;
  c.fn = fn;
  net.contacts.push_back(c);
  return static_cast<int>(net.contacts.size()) - 1;
}

/// A vertical chain: base particle 0, bulk particles 1..m above it with weight p for
/// particle p. Contact k joins particle k+1 to the one below it, so it carries
/// sum_{p=k+1}^{m} p.
template <int D>
ContactNetwork<D> chain(int m) {
  ContactNetwork<D> net;
  add_particle(net, at<D>(0, 0), 0.0, Role::base);
  for (int k = 0; k < m; ++k) {
    add_particle(net, at<D>(0, k + 1.0), k + 1.0);
    connect(net, k + 1, k);  // from the upper particle down to its support
  }
  return net;
}

/// Symmetric binary tree: levels 0 (root, top) .. L (2^L base leaves). Every bulk node has
/// weight 1 and two supports below; each leaf receives exactly 1 - 2^-L.
template <int D>
ContactNetwork<D> binary_tree(int levels) {
  ContactNetwork<D> net;
  std::vector<std::vector<int>> id(levels + 1);
  for (int l = 0; l <= levels; ++l)
    for (int k = 0; k < (1 << l); ++k) {
      const double x = (k + 0.5) * std::ldexp(1.0, levels - l);
      id[l].push_back(add_particle(net, at<D>(x, levels - l), l == levels ? 0.0 : 1.0,
                                   l == levels ? Role::base : Role::bulk));
    }
  for (int l = 0; l < levels; ++l)
    for (int k = 0; k < (1 << l); ++k) {
      connect(net, id[l][k], id[l + 1][2 * k]);
      connect(net, id[l + 1][2 * k + 1], id[l][k]);  // stored the other way round on purpose
    }
  return net;
}

/// Triangular lattice: row n = 0 (top) .. m (base), row n has n + 1 particles at
/// x = k - n/2; (n, k) rests on (n+1, k) and (n+1, k+1). Horizontal neighbours touch too
/// (exactly horizontal contacts, which count for neither side). Only the apex has weight
/// (1), unless all_weighted. Returns the ids by row.
template <int D>
ContactNetwork<D> pascal_lattice(int m, bool all_weighted = false,
                                 std::vector<std::vector<int>>* rows = nullptr) {
  ContactNetwork<D> net;
  const double dy = std::sqrt(3.0) / 2;
  std::vector<std::vector<int>> id(m + 1);
  for (int n = 0; n <= m; ++n)
    for (int k = 0; k <= n; ++k) {
      const bool base = n == m;
      const double w = base ? 0.0 : (all_weighted || n == 0 ? 1.0 : 0.0);
      id[n].push_back(add_particle(net, at<D>(k - 0.5 * n, (m - n) * dy), w,
                                   base ? Role::base : Role::bulk));
    }
  for (int n = 0; n < m; ++n)
    for (int k = 0; k <= n; ++k) {
      connect(net, id[n][k], id[n + 1][k]);
      connect(net, id[n + 1][k + 1], id[n][k]);
    }
  for (int n = 0; n <= m; ++n)
    for (int k = 0; k < n; ++k) connect(net, id[n][k], id[n][k + 1]);
  if (rows) *rows = id;
  return net;
}

/// Random layered network: `layers` rows of `per_row` particles at random lateral positions
/// in [0, width) (x and, in 3D, y), heights (layers - j) + U(-0.2, 0.2); each particle rests
/// on 1-3 particles of the next row (nearest first) and, with probability `long_links`,
/// is linked to a random other particle of its own row (a long, nearly horizontal link
/// that counts for the higher one: a stress test of the walk, not a packing). The last row
/// is the base. Weights in [0.5, 1.5].
template <int D>
ContactNetwork<D> random_layers(int layers, int per_row, double width, std::uint64_t seed,
                                double long_links = 0.3) {
  ContactNetwork<D> net;
  Rng rng(seed);
  std::vector<std::vector<int>> row(layers);
  for (int j = 0; j < layers; ++j)
    for (int k = 0; k < per_row; ++k) {
      const bool base = j == layers - 1;
      const double x = rng.uniform(0, width), y = D == 3 ? rng.uniform(0, width) : 0.0;
      const double h = (layers - 1 - j) + (base ? 0.0 : rng.uniform(-0.2, 0.2));
      row[j].push_back(add_particle(net, at<D>(x, h, y), base ? 0.0 : rng.uniform(0.5, 1.5),
                                    base ? Role::base : Role::bulk));
    }
  for (int j = 0; j + 1 < layers; ++j)
    for (int a : row[j]) {
      // The supports: the nearest 1-3 particles of the next row.
      const int want = 1 + static_cast<int>(rng.below(3));
      std::vector<std::pair<double, int>> by_distance;
      for (int b : row[j + 1])
        by_distance.push_back({(net.position[b] - net.position[a]).squaredNorm(), b});
      std::sort(by_distance.begin(), by_distance.end());
      for (int s = 0; s < want; ++s)
        connect(net, a, by_distance[s].second, rng.uniform(0.1, 2.0));
      const int other = row[j][rng.below(static_cast<std::uint64_t>(per_row))];
      if (other != a && rng.uniform() < long_links) connect(net, a, other, rng.uniform(0.1, 2.0));
    }
  return net;
}

}  // namespace grainline::test
