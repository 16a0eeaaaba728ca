#pragma once
// The random-walk (RW) transmission model: SPEC §6 and paper Methods 1, eqs. (2)-(4).
//
// Each bulk particle's weight is carried to the boundary by walkers that step, from the
// particle they stand on, to one of its *downward* supports (a contact partner b with
// n_ab·ĝ > 0). Two estimators share one graph:
//   random_walk_monte_carlo  the paper's: RW^i walkers per bulk particle (eqs. 2-4);
//   random_walk_exact        the RW^i -> infinity limit. Every step goes down, so the
//                            downward graph is acyclic and the expectation is one sweep
//                            over the particles in topological (top-down) order.
// Readings (docs/random-walk.md): the choice rule is a policy (uniform by default);
// plane walls support a particle when the upward direction lies in their friction cone;
// weight with no downward path is *stranded* and reported, never dropped.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::analysis {

/// One downward option of a particle, as a choice policy sees it.
template <int D>
struct Support {
  std::int32_t from = 0;     // the particle the walker stands on
  std::int32_t contact = 0;  // index into net.contacts
  std::int32_t target = 0;   // supporting particle (>= 0) or NetworkContact::plane_code(k)
  Vec<D> direction = Vec<D>::Zero();  // unit, from `from` towards the support
  double cos_gravity = 0;    // direction · ĝ
  double fn = 0;             // the contact's DEM normal force, N
  bool to_plane() const { return target < 0; }
};

// ---- Choice rules. A policy returns a non-negative weight per support; the walker picks
// a support with probability weight / (sum over the particle's supports). Weight 0 means
// "never chosen"; a particle whose supports all weigh 0 is a dead end.

/// SPEC §6 reading of the paper: every downward contact equally likely.
struct UniformChoice {
  template <int D>
  double operator()(const Support<D>&) const { return 1.0; }
};
/// Proportional to the DEM normal force (contacts carrying no force are never chosen).
struct NormalForceChoice {
  template <int D>
  double operator()(const Support<D>& s) const { return s.fn > 0 ? s.fn : 0.0; }
};
/// Proportional to (n·ĝ)^power: steep contacts preferred. Note that a vertical
/// frictional wall (n·ĝ = 0) then gets weight 0 and never takes load.
struct AlignmentChoice {
  double power = 1.0;
  template <int D>
  double operator()(const Support<D>& s) const {
    return s.cos_gravity > 0 ? std::pow(s.cos_gravity, power) : 0.0;
  }
};

template <class P, int D>
concept ChoicePolicy = requires(const P& p, const Support<D>& s) {
  { p(s) } -> std::convertible_to<double>;
};

/// Which plane contacts can take a walker (the paper's silos also have smooth walls).
enum class PlaneSupport {
  /// Default. The plane supports the particle if the upward direction lies inside its
  /// friction cone, n·ĝ > -μ/sqrt(1+μ²): floors (n·ĝ > 0) always, frictional vertical
  /// walls too (they carry vertical load by friction: Janssen), frictionless vertical
  /// walls never. With μ = 0 this is the particle rule n·ĝ > 0.
  friction_cone,
  /// Like a particle contact: n·ĝ > 0 only (floors yes, vertical walls never).
  geometric,
  /// Planes never take load; walkers with no other support are stranded.
  none,
};

struct DownwardOptions {
  PlaneSupport planes = PlaneSupport::friction_cone;
  /// Contacts with |n·ĝ| <= this count for neither side. Normals computed from positions
  /// carry ~1e-16 of rounding; 1e-12 absorbs it (so a horizontal contact cannot point
  /// "down" both ways or close a cycle) without touching any physical contact.
  double horizontal_tolerance = 1e-12;
};

/// A choosable step of the walk, stored flat per particle (CSR).
struct WalkStep {
  std::int32_t target = 0;   // particle (>= 0) or plane code (< 0)
  std::int32_t contact = 0;  // index into net.contacts
  double probability = 0;
  double cumulative = 0;     // sum of probabilities up to and including this step (last: 1)
};

/// The downward-support graph of a network under a choice policy: per particle its
/// choosable steps with probabilities, and a topological order (top down). Built once
/// (O(particles + contacts)), used by both estimators and the continuum estimator.
template <int D>
class DownwardGraph {
 public:
  template <class Policy = UniformChoice>
    requires ChoicePolicy<Policy, D>
  explicit DownwardGraph(const ContactNetwork<D>& net, const Policy& policy = {},
                         const DownwardOptions& options = {});

  std::size_t particles() const { return absorbing_.size(); }
  std::size_t contacts() const { return n_contacts_; }
  std::size_t planes() const { return n_planes_; }
  /// Boundary particles (Role::base, Role::wall) absorb walkers and have no steps.
  bool absorbing(std::size_t i) const { return absorbing_[i] != 0; }
  std::span<const WalkStep> steps(std::size_t i) const {
    return {steps_.data() + offset_[i], steps_.data() + offset_[i + 1]};
  }
  /// Step vectors (from the particle's centre to the support's centre, or to the foot of
  /// the perpendicular on a plane), parallel to steps(i).
  std::span<const Vec<D>> displacements(std::size_t i) const {
    return {displacement_.data() + offset_[i], displacement_.data() + offset_[i + 1]};
  }
  /// Every particle after all particles that can step onto it (Kahn's algorithm on the
  /// graph itself, not a sort by height: exact ties and near-horizontal contacts are safe).
  const std::vector<std::int32_t>& order() const { return order_; }
  /// Bulk particles with no step (rattlers and dead ends): where weight is stranded.
  std::size_t dead_ends() const { return dead_ends_; }
  std::size_t total_steps() const { return steps_.size(); }

  // CSR access for hot loops.
  const std::vector<std::uint32_t>& offsets() const { return offset_; }
  const std::vector<WalkStep>& flat_steps() const { return steps_; }

 private:
  void build_order();

  std::vector<std::uint8_t> absorbing_;
  std::vector<std::uint32_t> offset_;
  std::vector<WalkStep> steps_;
  std::vector<Vec<D>> displacement_;
  std::vector<std::int32_t> order_;
  std::size_t n_contacts_ = 0, n_planes_ = 0, dead_ends_ = 0;
};

/// Loads from either estimator, in newtons (weights), indexed like the network.
struct RandomWalkResult {
  std::vector<double> boundary_load;  // F_j^RW per particle, eq. (3); 0 on bulk particles
  std::vector<double> contact_load;   // F_c^RW per contact (like net.contacts), eq. (4)
  std::vector<double> plane_load;     // load absorbed by each plane (like net.planes)
  std::vector<double> through_load;   // load passing through each particle (own + from above)
  std::vector<double> stranded;       // load stopped on each particle with no downward path
  double source_weight = 0;     // Σ W_i over bulk particles
  double stranded_own = 0;      // dead ends' (rattlers') own weight, exact in both estimators
  double stranded_arrived = 0;  // weight from above that reached a dead end
  std::size_t dead_ends = 0;    // bulk particles with no downward path
  // Monte Carlo only (empty / 0 for the exact sweep).
  int walks_per_source = 0;     // RW^i
  std::uint64_t steps_taken = 0;
  /// Estimated variance of each MC load (sum over sources of the sample variance of the
  /// per-source mean, eq. 2), when MonteCarloOptions::estimate_variance is set.
  std::vector<double> boundary_load_variance, contact_load_variance, plane_load_variance;

  bool exact() const { return walks_per_source == 0; }
  double absorbed_by_particles() const { return sum(boundary_load); }
  double absorbed_by_planes() const { return sum(plane_load); }
  double stranded_weight() const { return stranded_own + stranded_arrived; }
  /// source_weight - (everything absorbed + stranded): zero up to rounding.
  double balance() const {
    return source_weight - absorbed_by_particles() - absorbed_by_planes() - sum(stranded);
  }

 private:
  static double sum(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s;
  }
};

struct MonteCarloOptions {
  int walks_per_source = 25;  // RW^i (paper default, Fig. 5)
  std::uint64_t seed = 1;
  /// Worker threads (0: hardware concurrency). The result does not depend on it: walker
  /// streams are per source particle and tallies are exact integer sums.
  int threads = 1;
  bool estimate_variance = false;  // costs a sort of each source's walk records
};

// ---------------------------------------------------------------------------------------

template <int D>
template <class Policy>
  requires ChoicePolicy<Policy, D>
DownwardGraph<D>::DownwardGraph(const ContactNetwork<D>& net, const Policy& policy,
                                const DownwardOptions& options) {
  net.validate();
  require(options.horizontal_tolerance >= 0 && options.horizontal_tolerance < 0.5,
          "DownwardOptions::horizontal_tolerance must be in [0, 0.5), got ",
          options.horizontal_tolerance);
  const std::size_t n = net.size();
  require(n < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) &&
              net.contacts.size() < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
          "random walk: more than 2^31 particles or contacts");
  n_contacts_ = net.contacts.size();
  n_planes_ = net.planes.size();
  absorbing_.resize(n);
  for (std::size_t i = 0; i < n; ++i) absorbing_[i] = is_boundary(net.role[i]) ? 1 : 0;
  const Vec<D>& g = net.gravity_direction;
  const double tol = options.horizontal_tolerance;

  struct Candidate {
    std::int32_t from, target, contact;
    double weight;
    Vec<D> displacement;
  };
  std::vector<Candidate> cand;
  cand.reserve(net.contacts.size());
  auto offer = [&](std::int32_t from, std::int32_t target, std::int32_t contact,
                   const Vec<D>& dir, double fn, const Vec<D>& disp) {
    if (absorbing_[static_cast<std::size_t>(from)]) return;  // absorbed: walks stop here
    Support<D> s;
    s.from = from;
    s.contact = contact;
    s.target = target;
    s.direction = dir;
    s.cos_gravity = dir.dot(g);
    s.fn = fn;
    const double w = static_cast<double>(policy(s));
    require(std::isfinite(w) && w >= 0, "random walk: the choice policy gave weight ", w,
            " to contact ", contact, " (weights must be finite and >= 0)");
    if (w > 0) cand.push_back({from, target, contact, w, disp});
  };
  for (std::size_t c = 0; c < net.contacts.size(); ++c) {
    const auto& k = net.contacts[c];
    const auto ci = static_cast<std::int32_t>(c);
    const double cg = k.normal.dot(g);
    if (k.with_plane()) {
      const auto& pl = net.planes[static_cast<std::size_t>(k.plane_index())];
      double threshold = tol;
      if (options.planes == PlaneSupport::none) continue;
      if (options.planes == PlaneSupport::friction_cone && pl.mu > 0)
        threshold = tol - pl.mu / std::sqrt(1 + pl.mu * pl.mu);
      if (cg > threshold) {
        const Vec<D>& xa = net.position[static_cast<std::size_t>(k.a)];
        // Foot of the perpendicular from a's centre on the plane.
        const Vec<D> foot = xa - (xa - pl.point).dot(pl.normal) * pl.normal;
        offer(k.a, k.b, ci, k.normal, k.fn, foot - xa);
      }
    } else {
      const Vec<D> d = net.position[static_cast<std::size_t>(k.b)] -
                       net.position[static_cast<std::size_t>(k.a)];
      if (cg > tol) offer(k.a, k.b, ci, k.normal, k.fn, d);            // b supports a
      else if (cg < -tol) offer(k.b, k.a, ci, -k.normal, k.fn, -d);    // a supports b
    }
  }

  // Counting sort by `from`, stable in contact order.
  offset_.assign(n + 1, 0);
  for (const auto& c : cand) ++offset_[static_cast<std::size_t>(c.from) + 1];
  for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
  steps_.resize(cand.size());
  displacement_.resize(cand.size());
  std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
  for (const auto& c : cand) {
    const std::uint32_t k = fill[static_cast<std::size_t>(c.from)]++;
    steps_[k] = {c.target, c.contact, c.weight, 0.0};
    displacement_[k] = c.displacement;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t b = offset_[i], e = offset_[i + 1];
    if (b == e) {
      if (!absorbing_[i]) ++dead_ends_;
      continue;
    }
    double total = 0;
    for (std::uint32_t k = b; k < e; ++k) total += steps_[k].probability;
    double run = 0;
    for (std::uint32_t k = b; k < e; ++k) {
      steps_[k].probability /= total;
      run += steps_[k].probability;
      steps_[k].cumulative = run;
    }
    steps_[e - 1].cumulative = 1.0;  // so a uniform draw in [0, 1) always lands
  }
  build_order();
}

template <int D>
void DownwardGraph<D>::build_order() {
  const std::size_t n = particles();
  std::vector<std::uint32_t> indeg(n, 0);
  for (const auto& s : steps_)
    if (s.target >= 0) ++indeg[static_cast<std::size_t>(s.target)];
  order_.clear();
  order_.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (indeg[i] == 0) order_.push_back(static_cast<std::int32_t>(i));
  for (std::size_t head = 0; head < order_.size(); ++head) {
    const auto i = static_cast<std::size_t>(order_[head]);
    for (std::uint32_t k = offset_[i]; k < offset_[i + 1]; ++k) {
      const std::int32_t t = steps_[k].target;
      if (t >= 0 && --indeg[static_cast<std::size_t>(t)] == 0) order_.push_back(t);
    }
  }
  if (order_.size() == n) return;

  // A cycle: only possible when stored normals disagree with the positions. Every
  // particle left over has a left-over predecessor; walk back until one repeats.
  std::vector<std::uint8_t> done(n, 0);
  for (const std::int32_t i : order_) done[static_cast<std::size_t>(i)] = 1;
  std::vector<std::int32_t> pred(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (!done[i])
      for (std::uint32_t k = offset_[i]; k < offset_[i + 1]; ++k)
        if (steps_[k].target >= 0 && !done[static_cast<std::size_t>(steps_[k].target)])
          pred[static_cast<std::size_t>(steps_[k].target)] = static_cast<std::int32_t>(i);
  std::size_t p = 0;
  while (done[p]) ++p;
  std::vector<std::uint8_t> seen(n, 0);
  while (!seen[p]) {
    seen[p] = 1;
    p = static_cast<std::size_t>(pred[p]);
  }
  std::string cycle = std::to_string(p);  // p is on the cycle; list it forwards
  int len = 0;
  for (std::size_t q = static_cast<std::size_t>(pred[p]); q != p && len < 8;
       q = static_cast<std::size_t>(pred[q]), ++len)
    cycle = std::to_string(q) + " -> " + cycle;
  cycle = (len == 8 ? "... -> " : std::to_string(p) + " -> ") + cycle;
  fail("random walk: the downward-contact graph has a cycle (", cycle,
       "): stored contact normals disagree with the positions or are nearly horizontal. "
       "Recompute the normals from the positions, or raise "
       "DownwardOptions::horizontal_tolerance so near-horizontal contacts count for "
       "neither side");
}

namespace detail {

inline RandomWalkResult make_result(std::size_t n, std::size_t contacts, std::size_t planes) {
  RandomWalkResult r;
  r.boundary_load.assign(n, 0.0);
  r.contact_load.assign(contacts, 0.0);
  r.plane_load.assign(planes, 0.0);
  r.through_load.assign(n, 0.0);
  r.stranded.assign(n, 0.0);
  return r;
}

template <int D>
void check_graph_matches(const ContactNetwork<D>& net, const DownwardGraph<D>& g) {
  require(g.particles() == net.size() && g.contacts() == net.contacts.size() &&
              g.planes() == net.planes.size(),
          "random walk: the DownwardGraph was built from a different network (",
          g.particles(), " particles, ", g.contacts(), " contacts, ", g.planes(),
          " planes; this network has ", net.size(), ", ", net.contacts.size(), ", ",
          net.planes.size(), ")");
}

}  // namespace detail

/// The exact expectation of the RW (RW^i -> infinity): one pass in topological order,
/// each particle splitting its accumulated load over its steps by their probabilities.
/// O(particles + steps). Weight is conserved per particle up to one rounding (the last
/// step takes the remainder).
template <int D>
RandomWalkResult random_walk_exact(const ContactNetwork<D>& net, const DownwardGraph<D>& g) {
  detail::check_graph_matches(net, g);
  const std::size_t n = net.size();
  RandomWalkResult r = detail::make_result(n, net.contacts.size(), net.planes.size());
  r.dead_ends = g.dead_ends();
  std::vector<double>& load = r.through_load;
  for (std::size_t i = 0; i < n; ++i)
    if (!g.absorbing(i)) {
      load[i] = net.weight[i];
      r.source_weight += net.weight[i];
    }
  for (const std::int32_t ii : g.order()) {
    const auto i = static_cast<std::size_t>(ii);
    const double l = load[i];
    if (g.absorbing(i)) {
      r.boundary_load[i] = l;
      continue;
    }
    const auto steps = g.steps(i);
    if (steps.empty()) {
      r.stranded[i] = l;
      r.stranded_own += net.weight[i];
      r.stranded_arrived += l - net.weight[i];
      continue;
    }
    double rest = l;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const double f = k + 1 < steps.size() ? l * steps[k].probability : rest;
      rest -= f;
      r.contact_load[static_cast<std::size_t>(steps[k].contact)] += f;
      if (steps[k].target >= 0) load[static_cast<std::size_t>(steps[k].target)] += f;
      else r.plane_load[static_cast<std::size_t>(-1 - steps[k].target)] += f;
    }
  }
  return r;
}

template <int D, class Policy = UniformChoice>
  requires ChoicePolicy<Policy, D>
RandomWalkResult random_walk_exact(const ContactNetwork<D>& net, const Policy& policy = {},
                                   const DownwardOptions& options = {}) {
  return random_walk_exact(net, DownwardGraph<D>(net, policy, options));
}

namespace detail {

// Per-thread integer tallies. Loads are counted in fixed-point units (scale = 2^62 / total
// source weight), so sums are exact and independent of the order threads add them in.
struct WalkTally {
  std::vector<std::int64_t> boundary, contact, plane, through, stranded;
  std::vector<std::int64_t> var_boundary, var_contact, var_plane;
  std::uint64_t steps = 0;
  std::vector<std::int32_t> ends, visits;  // per-source scratch (variance only)

  WalkTally(std::size_t n, std::size_t nc, std::size_t np, bool variance)
      : boundary(n, 0), contact(nc, 0), plane(np, 0), through(n, 0), stranded(n, 0) {
    if (variance) {
      var_boundary.assign(n, 0);
      var_contact.assign(nc, 0);
      var_plane.assign(np, 0);
    }
  }
};

// Adds Σ_j W_i² c_j (RW - c_j) / (RW² (RW - 1)) (the sample variance of source i's mean
// contribution to target j, eq. 2) for the sorted records in `rec`.
inline void add_variance(std::vector<std::int32_t>& rec, double term_per_c, int walks,
                         double var_scale, std::int64_t* lo, std::size_t lo_size,
                         std::int64_t* hi) {
  std::sort(rec.begin(), rec.end());
  for (std::size_t a = 0; a < rec.size();) {
    std::size_t b = a;
    while (b < rec.size() && rec[b] == rec[a]) ++b;
    const double c = static_cast<double>(b - a);
    const auto units = static_cast<std::int64_t>(std::llround(term_per_c * c * (walks - c) * var_scale));
    const auto idx = static_cast<std::size_t>(rec[a]);
    if (idx < lo_size) lo[idx] += units;
    else hi[idx - lo_size] += units;
    a = b;
  }
}

}  // namespace detail

/// The paper's Monte Carlo estimator: RW^i walks from every bulk particle of nonzero
/// weight, each carrying W_i / RW^i (eqs. 2-4). Walks of particle i draw from
/// Rng::stream(seed, i): the same seed gives the same bits, on any number of threads.
template <int D>
RandomWalkResult random_walk_monte_carlo(const ContactNetwork<D>& net, const DownwardGraph<D>& g,
                                         const MonteCarloOptions& options = {}) {
  detail::check_graph_matches(net, g);
  const int walks = options.walks_per_source;
  require(walks >= 1, "MonteCarloOptions::walks_per_source must be >= 1, got ", walks);
  require(!options.estimate_variance || walks >= 2,
          "MonteCarloOptions: estimate_variance needs walks_per_source >= 2");
  require(options.threads >= 0, "MonteCarloOptions::threads must be >= 0 (0: all cores)");
  const std::size_t n = net.size(), nc = net.contacts.size(), np = net.planes.size();
  RandomWalkResult r = detail::make_result(n, nc, np);
  r.walks_per_source = walks;
  r.dead_ends = g.dead_ends();

  std::vector<std::int32_t> sources;
  double w2 = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!g.absorbing(i)) {
      r.source_weight += net.weight[i];
      if (g.steps(i).empty()) r.stranded_own += net.weight[i];  // deterministic: exact
      if (net.weight[i] > 0) {
        sources.push_back(static_cast<std::int32_t>(i));
        w2 += net.weight[i] * net.weight[i];
      }
    }
  if (sources.empty()) return r;
  const double scale = 0x1.0p62 / r.source_weight;
  // Per target the variance sum is at most Σ W_i² / (4 (RW - 1)): this keeps it < 2^62.
  const double var_scale = options.estimate_variance ? 0x1.0p62 * 4.0 * (walks - 1) / w2 : 0.0;

  const auto& off = g.offsets();
  const auto& st = g.flat_steps();
  auto walk_source = [&](std::int32_t src, detail::WalkTally& t) {
    const auto s0 = static_cast<std::size_t>(src);
    const auto q_total = static_cast<std::int64_t>(std::llround(net.weight[s0] * scale));
    const std::int64_t q_base = q_total / walks, q_extra = q_total % walks;
    Rng rng = Rng::stream(options.seed, static_cast<std::uint64_t>(src));
    if (options.estimate_variance) {
      t.ends.clear();
      t.visits.clear();
    }
    for (int w = 0; w < walks; ++w) {
      const std::int64_t q = q_base + (w < q_extra ? 1 : 0);
      std::size_t p = s0;
      t.through[p] += q;
      for (;;) {
        if (g.absorbing(p)) {
          t.boundary[p] += q;
          if (options.estimate_variance) t.ends.push_back(static_cast<std::int32_t>(p));
          break;
        }
        const std::uint32_t b = off[p], e = off[p + 1];
        if (b == e) {
          t.stranded[p] += q;
          break;
        }
        std::uint32_t k = b;
        if (e - b > 1) {
          // The first step whose cumulative probability exceeds u, counted without a
          // data-dependent branch (the choice is random, so a branch mispredicts).
          const double u = rng.uniform();
          for (std::uint32_t j = b; j + 1 < e; ++j) k += u >= st[j].cumulative ? 1u : 0u;
        }
        ++t.steps;
        const auto c = static_cast<std::size_t>(st[k].contact);
        t.contact[c] += q;
        if (options.estimate_variance) t.visits.push_back(st[k].contact);
        const std::int32_t target = st[k].target;
        if (target < 0) {
          t.plane[static_cast<std::size_t>(-1 - target)] += q;
          if (options.estimate_variance)
            t.ends.push_back(static_cast<std::int32_t>(n) + (-1 - target));
          break;
        }
        p = static_cast<std::size_t>(target);
        t.through[p] += q;
      }
    }
    if (options.estimate_variance) {
      const double wi = net.weight[s0];
      const double term = wi * wi / (static_cast<double>(walks) * walks * (walks - 1));
      detail::add_variance(t.ends, term, walks, var_scale, t.var_boundary.data(), n,
                           t.var_plane.data());
      detail::add_variance(t.visits, term, walks, var_scale, t.var_contact.data(), nc, nullptr);
    }
  };

  // Work is handed out in fixed blocks of sources; which thread takes which block does
  // not matter, because integer tallies add exactly.
  constexpr std::size_t k_block = 256;
  const std::size_t blocks = (sources.size() + k_block - 1) / k_block;
  std::size_t threads = options.threads == 0 ? std::max(1u, std::thread::hardware_concurrency())
                                             : static_cast<std::size_t>(options.threads);
  threads = std::min(threads, blocks);
  std::vector<detail::WalkTally> tallies;
  tallies.reserve(threads);
  for (std::size_t t = 0; t < threads; ++t)
    tallies.emplace_back(n, nc, np, options.estimate_variance);
  std::atomic<std::size_t> next{0};
  auto worker = [&](detail::WalkTally& t) {
    if (options.estimate_variance) {
      t.ends.reserve(static_cast<std::size_t>(walks));
      t.visits.reserve(static_cast<std::size_t>(walks) * 64);
    }
    for (std::size_t blk; (blk = next.fetch_add(1, std::memory_order_relaxed)) < blocks;) {
      const std::size_t end = std::min(sources.size(), (blk + 1) * k_block);
      for (std::size_t s = blk * k_block; s < end; ++s) walk_source(sources[s], t);
    }
  };
  if (threads == 1) {
    worker(tallies[0]);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker, std::ref(tallies[t]));
    for (auto& th : pool) th.join();
  }

  auto reduce = [&](auto member, std::vector<double>& out, double sc) {
    for (std::size_t k = 0; k < out.size(); ++k) {
      std::int64_t s = 0;
      for (const auto& t : tallies) s += (t.*member)[k];
      out[k] = static_cast<double>(s) / sc;
    }
  };
  using T = detail::WalkTally;
  reduce(&T::boundary, r.boundary_load, scale);
  reduce(&T::contact, r.contact_load, scale);
  reduce(&T::plane, r.plane_load, scale);
  reduce(&T::through, r.through_load, scale);
  reduce(&T::stranded, r.stranded, scale);
  if (options.estimate_variance) {
    r.boundary_load_variance.assign(n, 0.0);
    r.contact_load_variance.assign(nc, 0.0);
    r.plane_load_variance.assign(np, 0.0);
    reduce(&T::var_boundary, r.boundary_load_variance, var_scale);
    reduce(&T::var_contact, r.contact_load_variance, var_scale);
    reduce(&T::var_plane, r.plane_load_variance, var_scale);
  }
  for (const auto& t : tallies) r.steps_taken += t.steps;
  // Arrived = stranded minus the dead ends' own walks, in exact units (0 when none).
  std::int64_t stranded_units = 0, own_units = 0;
  for (const auto& t : tallies)
    for (std::int64_t u : t.stranded) stranded_units += u;
  for (const std::int32_t s : sources)
    if (g.steps(static_cast<std::size_t>(s)).empty())
      own_units += std::llround(net.weight[static_cast<std::size_t>(s)] * scale);
  r.stranded_arrived = static_cast<double>(stranded_units - own_units) / scale;
  return r;
}

template <int D, class Policy = UniformChoice>
  requires ChoicePolicy<Policy, D>
RandomWalkResult random_walk_monte_carlo(const ContactNetwork<D>& net,
                                         const MonteCarloOptions& options,
                                         const Policy& policy = {},
                                         const DownwardOptions& downward = {}) {
  return random_walk_monte_carlo(net, DownwardGraph<D>(net, policy, downward), options);
}

}  // namespace grainline::analysis
