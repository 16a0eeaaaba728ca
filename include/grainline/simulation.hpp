#pragma once
// The DEM step loop: gravity, contact forces (pairs and walls through one kernel),
// integration, neighbour rebuilds with contact history carried over, observers, the
// stability guard, energy accounting and checkpoints.
//
// One step, in the order of LAMMPS `run` with `fix nve/sphere` (SPEC §3a):
//   initial_integrate  (v += dt/2 f/m, x += dt v, w += dt/2 T/I for velocity Verlet)
//   rebuild neighbours if a particle moved more than half the skin (removing leavers)
//   forces             (gravity, pairs, walls; histories updated)
//   final_integrate    (v += dt/2 f/m, w += dt/2 T/I)
//   guard checks, observers
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include "grainline/analysis/contact_network.hpp"
#include "grainline/boundary/domain.hpp"
#include "grainline/boundary/plane_wall.hpp"
#include "grainline/contact/lanes_x86.hpp"
#include "grainline/contact/spring_dashpot.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/integrate/steppers.hpp"
#include "grainline/io/binary.hpp"
#include "grainline/neighbor/cell_list.hpp"
#include "grainline/neighbor/kdtree_search.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline {

enum class NeighborMethod : std::uint8_t { cell_list, kd_tree };

inline const char* to_string(NeighborMethod m) {
  return m == NeighborMethod::cell_list ? "cell-list" : "kd-tree";
}

/// Skipping settled work (off by default: it changes the result a little, and by how
/// much is measured in docs/speed-accuracy.md). A mobile particle that has been quiet
/// (|v| and R|w| below `speed`) for `quiet_time`, while all its contact partners were
/// quiet too, goes to sleep: it is held still, and a contact between two sleepers (or a
/// sleeper and a fixed particle) keeps the force it had instead of being evaluated. Only a
/// particle whose net force is below `wake_force` times its weight may sleep, and a
/// sleeper wakes as soon as a contact partner moves faster than `speed` or its net force
/// exceeds that bound again.
struct SleepOptions {
  bool enabled = false;
  double speed = 1e-4;       // m/s
  double quiet_time = 0.02;  // s
  double wake_force = 0.01;  // fraction of the particle's weight; also the balance needed to sleep
};

/// Settings of a simulation. Every default is the paper's or LAMMPS's unless noted.
template <int D>
struct SimulationOptions {
  Vec<D> gravity = -k_standard_gravity * up<D>();
  double skin = 0.1 * k_paper_diameter;  // Verlet skin, m (LAMMPS `neighbor 0.1 d_p bin`)
  NeighborMethod neighbor = NeighborMethod::cell_list;
  Domain<D> domain{};
  double density = k_paper_density;      // kg/m^3, for add_particle without a mass
  Shape2D shape2d = Shape2D::sphere;     // the paper's spheres in a plane
  /// Spatial sort of particles (by cell) every this many neighbour rebuilds; 0 = never.
  std::uint32_t sort_every_rebuilds = 50;

  // Stability guard.
  /// Refuse dt above this fraction of the one-contact stability limit 2/omega. Not 1: a
  /// grain with many contacts has faster modes than one contact, and the stability map
  /// (docs/speed-accuracy.md, study 2) shows columns and pours going unstable at
  /// 0.43-0.48 t_c, below the one-contact limit 0.634 t_c, often without a run-time
  /// symptom the guard could catch. 0.65 x 0.634 = 0.41 t_c refuses that band; the
  /// paper's t_c/50 is 20 times inside. Set 1 to reach the one-contact limit at your risk.
  double max_dt_fraction_of_limit = 0.65;
  /// Impact speed used to size the Hertz stiffness in the dt check, m/s.
  double hertz_impact_speed = 5.0;
  /// A run stops with an error if an overlap exceeds this fraction of the smaller radius.
  double max_overlap_fraction = 0.5;
  /// Check the mechanical energy every this many steps (0 = never) ...
  std::uint64_t energy_check_every = 1000;
  /// ... and fail if it grew by more than this fraction of its natural scale.
  double energy_growth_tolerance = 0.25;
  /// New particles may not overlap anything by more than this fraction of their radius.
  double insertion_overlap_tolerance = 1e-9;
  bool check_insertion_overlap = true;

  /// Keep an energy ledger (dashpot and friction dissipation); costs a few flops per contact.
  bool track_energy = false;

  /// Threads for the contact forces of this one run (OpenMP; 1 = serial). The result is
  /// the same bits for every thread count: contacts are found and evaluated in parallel,
  /// but their forces are added to the particles in one fixed order.
  int threads = 1;

  SleepOptions sleep{};
};

/// Energy of the system now, and what the ledger says was dissipated (J).
struct EnergyReport {
  double kinetic_translational = 0;
  double kinetic_rotational = 0;
  double potential = 0;        // -sum m g.x over mobile particles (reference: x = 0)
  double elastic = 0;          // springs of all contacts
  double dissipated_normal = 0;      // ledger: normal dashpots (0 if not tracked)
  double dissipated_tangential = 0;  // ledger: tangential dashpots and sliders
  /// Mechanical energy carried out by removed particles (leavers and remove_particles_if):
  /// always tracked, so the balance holds in open domains too.
  double removed = 0;
  double mechanical() const { return kinetic_translational + kinetic_rotational + potential + elastic; }
  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double total_with_dissipation() const { return mechanical() + dissipated_normal + dissipated_tangential + removed; }
};

/// Counts of particles that left the domain, by role (never silently lost).
struct RemovedCount {
  std::uint64_t total = 0;
  double mass = 0;
};

template <int D, class Law = contact::HookeHistory, class Stepper = integrate::VelocityVerlet>
class Simulation {
  static_assert(D == 2 || D == 3, "grainline simulates 2D and 3D packings");
  static_assert(integrate::Stepper<Stepper, D>, "Stepper must model grainline::integrate::Stepper");

 public:
  using State = typename Law::template State<D>;
  using Options = SimulationOptions<D>;
  using Observer = std::function<void(const Simulation&)>;
  static constexpr bool k_has_state = !std::is_empty_v<State>;
  static constexpr int dim = D;

  Simulation(const Law& law, double dt, const Options& opt = {}) : law_(law), opt_(opt) {
    require(std::isfinite(dt) && dt > 0, "time step dt = ", dt, " s must be finite and > 0");
    require(std::isfinite(opt.skin) && opt.skin >= 0, "skin ", opt.skin, " must be >= 0");
    require(all_finite<D>(opt.gravity), "gravity must be finite");
    require(opt.density > 0 && std::isfinite(opt.density), "density ", opt.density, " must be > 0");
    require(opt.max_overlap_fraction > 0, "max_overlap_fraction must be > 0");
    require(opt.threads >= 1, "threads = ", opt.threads, " must be >= 1");
    require(!opt.sleep.enabled || (opt.sleep.speed > 0 && opt.sleep.quiet_time >= 0 && opt.sleep.wake_force > 0),
            "sleep options: speed and wake_force must be > 0, quiet_time >= 0");
    opt_.domain.validate();
    dt_ = dt;
  }

  // ---------------------------------------------------------------- setting up

  /// Adds a particle of the given radius; its mass comes from the options' density and
  /// shape convention. Base and wall particles are fixed. Returns its index (indices
  /// change when particles are sorted or removed; ids never do).
  std::size_t add_particle(const Vec<D>& x, double radius, Role role = Role::bulk,
                           const Vec<D>& v = Vec<D>::Zero()) {
    require(std::isfinite(radius) && radius > 0, "add_particle: radius ", radius,
            " must be finite and > 0");
    return add_particle_with_mass(x, radius, default_mass(radius), role, v);
  }

  std::size_t add_particle_with_mass(const Vec<D>& x, double radius, double mass, Role role,
                                     const Vec<D>& v = Vec<D>::Zero()) {
    Vec<D> xw = x;
    opt_.domain.wrap(xw);
    // p_.add validates everything before it changes anything: a refused particle leaves
    // no trace (no id used, no state touched).
    const std::size_t i =
        p_.add(xw, radius, mass, role, next_id_, time_, v, ParticleSet<D>::inertia_factor(opt_.shape2d));
    if (!has_fresh_) {
      has_fresh_ = true;
      first_fresh_id_ = next_id_;
    }
    ++next_id_;
    // A new particle has no contact (it may not overlap): its force is its weight, so the
    // next half kick is right without re-evaluating every force.
    if (!p_.is_fixed(i)) p_.f[i] = mass * opt_.gravity;
    for (auto& ws : wall_state_) ws.push_back(State{});
    asleep_.push_back(0);
    quiet_.push_back(0);
    moving_.push_back(1);
    dt_checked_ = false;
    need_rebuild_ = true;
    if (!p_.is_fixed(i)) energy_ref_ += particle_energy(i);
    return i;
  }

  /// Mass the simulation gives a particle of this radius.
  double default_mass(double radius) const {
    if (D == 2 && opt_.shape2d == Shape2D::disc) return opt_.density * k_pi * radius * radius * (2 * radius);
    return sphere_mass(radius, opt_.density);
  }

  void add_wall(const PlaneWall<D>& w) {
    w.validate();
    walls_.push_back(w);
    wall_law_.emplace_back(w.params);
    wall_state_.emplace_back(p_.size(), State{});
    dt_checked_ = false;
    forces_current_ = false;
    need_rebuild_ = true;
  }

  /// Removes every mobile or fixed particle for which pred(particles, index) is true
  /// (e.g. opening a hopper gate). Returns how many were removed.
  template <class Pred>
  std::size_t remove_particles_if(Pred pred) {
    std::vector<std::uint32_t> keep;
    keep.reserve(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (!pred(std::as_const(p_), i)) keep.push_back(static_cast<std::uint32_t>(i));
      else if (!p_.is_fixed(i)) energy_ref_ -= particle_energy(i);
    }
    const std::size_t removed = p_.size() - keep.size();
    if (removed == 0) return 0;
    // What leaves with them, springs of their contacts included: the difference.
    const double before = energy().mechanical();
    apply_reorder(keep);
    removed_energy_ += before - energy().mechanical();
    forces_current_ = false;
    need_rebuild_ = true;
    return removed;
  }

  /// Puts particle order[k] at index k (a permutation of 0..n-1), carrying every contact
  /// history with its pair. The engine sorts by cell on its own (sort_every_rebuilds); this
  /// is for a caller's own order.
  void reorder_particles(const std::vector<std::uint32_t>& order) {
    require(order.size() == p_.size(), "reorder_particles: order has ", order.size(),
            " entries for ", p_.size(), " particles");
    std::vector<char> seen(order.size(), 0);
    for (auto k : order) {
      require(k < order.size() && !seen[k], "reorder_particles: order is not a permutation");
      seen[k] = 1;
    }
    apply_reorder(order);
    need_rebuild_ = true;
  }

  // ---------------------------------------------------------------- running

  /// Advances `steps` steps.
  void run(std::uint64_t steps) {
    setup();
    for (std::uint64_t s = 0; s < steps; ++s) step_once();
  }

  /// Advances until stop(*this) is true (checked every `check_every` steps) or max_steps
  /// were done. Returns true if the condition ended the run.
  template <class Pred>
  bool run_until(Pred stop, std::uint64_t max_steps, std::uint64_t check_every = 1) {
    setup();
    check_every = std::max<std::uint64_t>(1, check_every);
    for (std::uint64_t s = 0; s < max_steps; ++s) {
      step_once();
      if ((s + 1) % check_every == 0 && stop(std::as_const(*this))) return true;
    }
    return false;
  }

  /// Calls f(*this) after every `every` steps (counted on the global step number).
  void add_observer(std::uint64_t every, Observer f) {
    require(every > 0, "observer interval must be > 0 steps");
    observers_.push_back({every, std::move(f)});
  }

  /// Throws grainline::Error if dt is above the stable limit of the stiffest contact the
  /// current particles can make; the message gives dt / t_coll and the limit.
  void check_time_step() const {
    double m_min = std::numeric_limits<double>::infinity(), r_min = m_min;
    bool any_fixed = false;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (p_.is_fixed(i)) {
        any_fixed = true;
        continue;
      }
      m_min = std::min(m_min, p_.mass[i]);
      r_min = std::min(r_min, p_.radius[i]);
    }
    if (!std::isfinite(m_min)) return;  // nothing moves
    // Two of the lightest particles make the lightest pair (m_eff = m/2); a fixed partner
    // or a wall gives m_eff = m. Check both pairings against the laws that apply.
    auto check = [&](const Law& law, double m_eff, double r_eff, const char* what) {
      const double k = law.stiffness(m_eff, r_eff, opt_.hertz_impact_speed);
      const double limit = contact::verlet_critical_dt(k, m_eff) * opt_.max_dt_fraction_of_limit;
      if (dt_ > limit) {
        const double tc = law.collision_time(m_eff, r_eff, opt_.hertz_impact_speed);
        fail("unstable time step: dt = ", dt_, " s is ", dt_ / tc, " t_coll (t_coll = ", tc,
             " s for ", what, "), above the stability limit ", limit, " s = ", limit / tc,
             " t_coll of ", Stepper::name, " (options.max_dt_fraction_of_limit = ",
             opt_.max_dt_fraction_of_limit, " of the one-contact limit 2/omega). Use dt <= t_coll/50 = ", tc / 50,
             " s (the paper's choice).");
      }
    };
    check(law_, 0.5 * m_min, 0.5 * r_min, "two of the lightest particles");
    if (any_fixed) check(law_, m_min, 0.5 * r_min, "the lightest particle on a fixed one");
    for (std::size_t k = 0; k < walls_.size(); ++k) check(wall_law_[k], m_min, r_min, "a wall contact");
  }

  // ---------------------------------------------------------------- state

  const ParticleSet<D>& particles() const { return p_; }
  /// Mutable access for setting velocities etc. Do not add or remove particles here: use
  /// add_particle / remove_particles_if, which keep contact histories consistent.
  ParticleSet<D>& particles_mut() {
    forces_current_ = false;
    return p_;
  }
  const Law& law() const { return law_; }
  const Options& options() const { return opt_; }
  const std::vector<PlaneWall<D>>& walls() const { return walls_; }
  double dt() const { return dt_; }
  double time() const { return time_; }
  std::uint64_t step() const { return step_; }
  std::uint64_t rebuild_count() const { return rebuilds_; }
  const RemovedCount& removed() const { return removed_; }
  std::uint64_t next_id() const { return next_id_; }
  /// Contacts (overlapping pairs and wall contacts) at the last force evaluation.
  std::size_t contact_count() const { return contacts_; }
  std::size_t pair_list_size() const { return pairs_.pair_count(); }
  std::size_t mobile_count() const {
    std::size_t n = 0;
    for (auto im : p_.inv_mass) n += im != 0.0;
    return n;
  }

  double kinetic_energy() const { return p_.kinetic_energy(); }

  /// Particles asleep now (SleepOptions), and whether particle i is.
  std::size_t asleep_count() const {
    std::size_t n = 0;
    for (auto a : asleep_) n += a;
    return n;
  }
  bool asleep(std::size_t i) const { return asleep_[i] != 0; }
  /// Contacts whose force was reused (not evaluated) at the last step.
  std::size_t frozen_contact_count() const { return frozen_used_; }

  EnergyReport energy() const {
    EnergyReport e;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (p_.is_fixed(i)) continue;
      e.kinetic_translational += 0.5 * p_.mass[i] * p_.v[i].squaredNorm();
      e.kinetic_rotational += 0.5 * DimTraits<D>::spin_norm2(p_.w[i]) / p_.inv_inertia[i];
      e.potential -= p_.mass[i] * opt_.gravity.dot(p_.x[i]);
    }
    e.elastic = elastic_energy();
    e.dissipated_normal = ledger_.normal_dashpot;
    e.dissipated_tangential = ledger_.tangential;
    e.removed = removed_energy_;
    return e;
  }

  /// The packing as a contact network (SPEC §6): particles, and every contact with its
  /// normal force (elastic + dashpot) and tangential force evaluated now (histories are
  /// not advanced).
  analysis::ContactNetwork<D> network() const {
    analysis::ContactNetwork<D> net;
    const std::size_t n = p_.size();
    net.position = p_.x;
    net.radius = p_.radius;
    net.role = p_.role;
    net.order = p_.id;
    net.weight.resize(n);
    const double g = opt_.gravity.norm();
    for (std::size_t i = 0; i < n; ++i) net.weight[i] = p_.mass[i] * g;
    net.gravity_direction = g > 0 ? Vec<D>(opt_.gravity / g) : Vec<D>(-up<D>());
    for (const auto& w : walls_)
      net.planes.push_back({w.point, w.normal, w.params.mu, w.role});
    for_each_contact([&](std::uint32_t i, std::int32_t j, const contact::ContactKinematics<D>& k,
                         const contact::ContactForce<D>& f) {
      analysis::NetworkContact<D> c;
      c.a = static_cast<std::int32_t>(i);
      c.b = j;
      c.normal = -k.n;  // the network's normal points from a towards its partner
      c.overlap = k.overlap;
      c.fn = f.fn;
      c.ft = f.ft;
      net.contacts.push_back(c);
    });
    return net;
  }

  /// Calls f(i, j, kinematics, force) for every contact now; j >= 0 a particle, j < 0 the
  /// plane -1-j. The force is that on i, evaluated from the stored history without
  /// advancing it.
  template <class F>
  void for_each_contact(F&& f) const {
    const ImageShiftsT shifts(opt_.domain);
    const bool periodic = opt_.domain.any_periodic();
    const std::uint32_t listed = listed_rows();
    for (std::uint32_t i = 0; i < listed; ++i) {
      for (std::uint32_t q = pairs_.row[i]; q < pairs_.row[i + 1]; ++q) {
        const std::uint32_t j = pairs_.partner[q];
        const Vec<D> xj = periodic ? Vec<D>(p_.x[j] + shifts.shift[pairs_.image[q]]) : p_.x[j];
        contact::ContactKinematics<D> k;
        if (!pair_kinematics(i, j, xj, k)) continue;
        State s = state_at(q);
        f(i, static_cast<std::int32_t>(j), k, law_.template evaluate<D>(k, pair_coefficients(i, j), s, 0.0));
      }
    }
    // Particles not in the pair list yet (added since the last step) have no history; the
    // next step refuses them if they overlap, but "now" includes them: search directly
    // (a batch against the packing, or everything before the first step; O(n) per particle).
    for (std::uint32_t i = listed; i < p_.size(); ++i) {
      for (std::uint32_t j = 0; j < i; ++j) {
        if (p_.is_fixed(i) && p_.is_fixed(j)) continue;
        Vec<D> xj = p_.x[j];
        if (periodic) {  // nearest image
          double best = HUGE_VAL;
          for (const auto& sh : shifts.shift) {
            const double d2 = (p_.x[i] - (p_.x[j] + sh)).squaredNorm();
            if (d2 < best) {
              best = d2;
              xj = p_.x[j] + sh;
            }
          }
        }
        contact::ContactKinematics<D> k;
        if (!pair_kinematics(i, j, xj, k)) continue;
        State s{};
        f(i, static_cast<std::int32_t>(j), k, law_.template evaluate<D>(k, pair_coefficients(i, j), s, 0.0));
      }
    }
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      for (std::uint32_t i = 0; i < p_.size(); ++i) {
        if (p_.is_fixed(i)) continue;
        contact::ContactKinematics<D> k;
        if (!wall_kinematics(w, i, k)) continue;
        State s = wall_state_[w][i];
        f(i, analysis::NetworkContact<D>::plane_code(static_cast<int>(w)), k,
          wall_law_[w].template evaluate<D>(k, wall_coefficients(w, i), s, 0.0));
      }
    }
  }

  // ---------------------------------------------------------------- checkpoints

  /// Writes the whole state (particles, contact histories, neighbour list, RNG, counters,
  /// step) so that load() + run gives the same bits as the uninterrupted run. `extra` is
  /// an opaque blob for the caller's own state (a deposition protocol's progress).
  void save_checkpoint(const std::string& path, const std::vector<unsigned char>& extra = {}) const {
    io::BinaryWriter w;
    w.put(std::string(Law::name()));
    w.put(std::string(Stepper::name));
    w.put<std::int32_t>(D);
    put_params(w, law_.params());
    w.put(dt_);
    w.put<D>(opt_.gravity);
    w.put(opt_.skin);
    w.put(opt_.neighbor);
    w.put<D>(opt_.domain.lo);
    w.put<D>(opt_.domain.hi);
    for (int k = 0; k < D; ++k) w.put(opt_.domain.bound[k]);
    w.put(opt_.density);
    w.put(opt_.shape2d);
    w.put(opt_.sort_every_rebuilds);
    w.put(opt_.track_energy);
    // counters
    w.put(step_);
    w.put(time_);
    w.put(next_id_);
    w.put(rebuilds_);
    w.put(removed_.total);
    w.put(removed_.mass);
    w.put(energy_ref_);
    w.put(energy_checked_);
    w.put(ledger_.normal_dashpot);
    w.put(ledger_.tangential);
    w.put(removed_energy_);
    w.put(has_fresh_);
    w.put(first_fresh_id_);
    for (auto s : rng_.state()) w.put(s);
    // walls
    w.put<std::uint64_t>(walls_.size());
    for (const auto& wl : walls_) {
      w.put<D>(wl.point);
      w.put<D>(wl.normal);
      put_params(w, wl.params);
      w.put(wl.role);
    }
    // particles
    auto vecs = [](io::BinaryWriter& b, const Vec<D>& v) { b.put<D>(v); };
    auto spin = [](io::BinaryWriter& b, const Spin<D>& s) { put_spin(b, s); };
    w.put_vector(p_.x, vecs);
    w.put_vector(p_.v, vecs);
    w.put_vector(p_.w, spin);
    w.put_vector(p_.f, vecs);
    w.put_vector(p_.torque, spin);
    w.put_vector(p_.radius);
    w.put_vector(p_.mass);
    w.put_vector(p_.inv_mass);
    w.put_vector(p_.inv_inertia);
    w.put_vector(p_.role);
    w.put_vector(p_.id);
    w.put_vector(p_.insert_time);
    // neighbour list and histories
    w.put(built_);
    w.put(need_rebuild_);
    w.put(forces_current_);
    w.put(rebuilds_since_sort_);
    w.put_vector(x_build_, vecs);
    w.put(opt_.sleep.enabled);
    w.put(opt_.sleep.speed);
    w.put(opt_.sleep.quiet_time);
    w.put(opt_.sleep.wake_force);
    w.put_vector(asleep_);
    w.put_vector(moving_);
    w.put_vector(quiet_);
    w.put_vector(frozen_ok_);
    w.put_vector(frozen_f_, vecs);
    w.put_vector(frozen_t_, spin);
    w.put_vector(pairs_.row);
    w.put_vector(pairs_.partner);
    w.put_vector(pairs_.image);
    auto st = [](io::BinaryWriter& b, const State& s) { put_state(b, s); };
    w.put_vector(state_, st);
    for (const auto& ws : wall_state_) w.put_vector(ws, st);
    w.put(extra.size());
    w.raw(extra.data(), extra.size());
    w.save(path, k_magic, k_format_version);
  }

  /// Restores a simulation saved by save_checkpoint. The law type, stepper and dimension
  /// must match the file (the error says which does not). Observers are not saved: add
  /// them again. `extra` receives the caller's blob.
  static Simulation load_checkpoint(const std::string& path, std::vector<unsigned char>* extra = nullptr,
                                    Options options = {}) {
    auto r = io::BinaryReader::load(path, k_magic, k_format_version);
    const auto law_name = r.get_string();
    const auto stepper_name = r.get_string();
    const auto dim = r.get<std::int32_t>();
    require(law_name == Law::name(), "checkpoint '", path, "' was written with contact law '",
            law_name, "', this program uses '", Law::name(), "'");
    require(stepper_name == Stepper::name, "checkpoint '", path, "' was written with integrator '",
            stepper_name, "', this program uses '", Stepper::name, "'");
    require(dim == D, "checkpoint '", path, "' holds a ", dim, "D simulation, this program is ", D, "D");
    const auto params = get_params(r);
    const double dt = r.get<double>();
    options.gravity = r.get_vec<D>();
    options.skin = r.get<double>();
    options.neighbor = r.get<NeighborMethod>();
    options.domain.lo = r.get_vec<D>();
    options.domain.hi = r.get_vec<D>();
    for (int k = 0; k < D; ++k) options.domain.bound[k] = r.get<Bound>();
    options.density = r.get<double>();
    options.shape2d = r.get<Shape2D>();
    options.sort_every_rebuilds = r.get<std::uint32_t>();
    options.track_energy = r.get<bool>();
    Simulation s(Law(params), dt, options);
    s.step_ = r.get<std::uint64_t>();
    s.time_ = r.get<double>();
    s.next_id_ = r.get<std::uint64_t>();
    s.rebuilds_ = r.get<std::uint64_t>();
    s.removed_.total = r.get<std::uint64_t>();
    s.removed_.mass = r.get<double>();
    s.energy_ref_ = r.get<double>();
    s.energy_checked_ = r.get<bool>();
    s.ledger_.normal_dashpot = r.get<double>();
    s.ledger_.tangential = r.get<double>();
    s.removed_energy_ = r.get<double>();
    s.has_fresh_ = r.get<bool>();
    s.first_fresh_id_ = r.get<std::uint64_t>();
    Rng::State rs;
    for (auto& x : rs) x = r.get<std::uint64_t>();
    s.rng_.set_state(rs);
    const auto nwalls = r.get<std::uint64_t>();
    require(nwalls < 1000000, "checkpoint '", path, "': implausible wall count ", nwalls);
    for (std::uint64_t k = 0; k < nwalls; ++k) {
      PlaneWall<D> wl;
      wl.point = r.get_vec<D>();
      wl.normal = r.get_vec<D>();
      wl.params = get_params(r);
      wl.role = r.get<Role>();
      s.walls_.push_back(wl);
      s.wall_law_.emplace_back(wl.params);
    }
    auto vecs = [](io::BinaryReader& b) { return b.get_vec<D>(); };
    auto spin = [](io::BinaryReader& b) { return get_spin(b); };
    const std::size_t vb = D * sizeof(double);
    s.p_.x = r.get_vector<Vec<D>>(vecs, vb);
    s.p_.v = r.get_vector<Vec<D>>(vecs, vb);
    s.p_.w = r.get_vector<Spin<D>>(spin, sizeof(double));
    s.p_.f = r.get_vector<Vec<D>>(vecs, vb);
    s.p_.torque = r.get_vector<Spin<D>>(spin, sizeof(double));
    s.p_.radius = r.get_vector<double>();
    s.p_.mass = r.get_vector<double>();
    s.p_.inv_mass = r.get_vector<double>();
    s.p_.inv_inertia = r.get_vector<double>();
    s.p_.role = r.get_vector<Role>();
    s.p_.id = r.get_vector<std::uint64_t>();
    s.p_.insert_time = r.get_vector<double>();
    const std::size_t n = s.p_.x.size();
    require(s.p_.v.size() == n && s.p_.w.size() == n && s.p_.f.size() == n && s.p_.torque.size() == n &&
                s.p_.radius.size() == n && s.p_.mass.size() == n && s.p_.inv_mass.size() == n &&
                s.p_.inv_inertia.size() == n && s.p_.role.size() == n && s.p_.id.size() == n &&
                s.p_.insert_time.size() == n,
            "checkpoint '", path, "' is inconsistent: particle arrays differ in length");
    s.built_ = r.get<bool>();
    s.need_rebuild_ = r.get<bool>();
    s.forces_current_ = r.get<bool>();
    s.rebuilds_since_sort_ = r.get<std::uint32_t>();
    s.x_build_ = r.get_vector<Vec<D>>(vecs, vb);
    s.opt_.sleep.enabled = r.get<bool>();
    s.opt_.sleep.speed = r.get<double>();
    s.opt_.sleep.quiet_time = r.get<double>();
    s.opt_.sleep.wake_force = r.get<double>();
    s.asleep_ = r.get_vector<std::uint8_t>();
    s.moving_ = r.get_vector<std::uint8_t>();
    s.quiet_ = r.get_vector<std::uint32_t>();
    s.frozen_ok_ = r.get_vector<std::uint8_t>();
    s.frozen_f_ = r.get_vector<Vec<D>>(vecs, vb);
    s.frozen_t_ = r.get_vector<Spin<D>>(spin, sizeof(double));
    require(s.asleep_.size() == n && s.moving_.size() == n && s.quiet_.size() == n, "checkpoint '", path,
            "' is inconsistent: sleep state does not match the particles");
    s.pairs_.row = r.get_vector<std::uint32_t>();
    s.pairs_.partner = r.get_vector<std::uint32_t>();
    s.pairs_.image = r.get_vector<std::uint8_t>();
    auto st = [](io::BinaryReader& b) { return get_state(b); };
    s.state_ = r.get_vector<State>(st, 0);
    for (std::uint64_t k = 0; k < nwalls; ++k) s.wall_state_.push_back(r.get_vector<State>(st, 0));
    const auto nextra = r.get<std::size_t>();
    std::vector<unsigned char> blob(std::min<std::size_t>(nextra, 1u << 30));
    require(blob.size() == nextra, "checkpoint '", path, "': implausible extra block size");
    r.raw(blob.data(), blob.size());
    require(r.at_end(), "checkpoint '", path, "' has unread data at the end");
    if (s.built_) {
      require(s.pairs_.row.size() == n + 1 && s.pairs_.row.back() == s.pairs_.partner.size() &&
                  (!k_has_state || s.state_.size() == s.pairs_.partner.size()) &&
                  (s.pairs_.image.empty() || s.pairs_.image.size() == s.pairs_.partner.size()) &&
                  s.x_build_.size() == n,
              "checkpoint '", path, "' is inconsistent: neighbour list does not match the particles");
      for (auto j : s.pairs_.partner)
        require(j < n, "checkpoint '", path, "' is inconsistent: pair partner out of range");
      s.refresh_coefficients();
      s.find_wall_candidates(s.x_build_);
    }
    for (const auto& ws : s.wall_state_)
      require(ws.size() == n, "checkpoint '", path, "' is inconsistent: wall history size");
    if (extra) *extra = std::move(blob);
    return s;
  }

  /// The simulation's random stream (deposition draws from it; it is checkpointed).
  Rng& rng() { return rng_; }

 private:
  using ImageShiftsT = neighbor::ImageShifts<D>;
  static constexpr const char* k_magic = "GRAINLINE-CHECKPOINT";
  static constexpr std::uint32_t k_format_version = 3;  // 3: energy carried out by removed particles

  struct ObserverEntry {
    std::uint64_t every;
    Observer f;
  };

  // ---- serialisation helpers
  static void put_params(io::BinaryWriter& w, const contact::ContactParams& p) {
    w.put(p.kn); w.put(p.kt); w.put(p.gamma_n); w.put(p.gamma_t); w.put(p.mu);
    w.put(p.restitution); w.put(p.gamma_t_ratio);
  }
  static contact::ContactParams get_params(io::BinaryReader& r) {
    contact::ContactParams p;
    p.kn = r.get<double>(); p.kt = r.get<double>(); p.gamma_n = r.get<double>();
    p.gamma_t = r.get<double>(); p.mu = r.get<double>(); p.restitution = r.get<double>();
    p.gamma_t_ratio = r.get<double>();
    return p;
  }
  static void put_spin(io::BinaryWriter& w, const Spin<D>& s) {
    if constexpr (D == 2) w.put(s); else w.put<3>(s);
  }
  static Spin<D> get_spin(io::BinaryReader& r) {
    if constexpr (D == 2) return r.get<double>(); else return r.get_vec<3>();
  }
  static void put_state(io::BinaryWriter& w, const State& s) {
    if constexpr (k_has_state) w.put<D>(s.xi);
    else { (void)w; (void)s; }
  }
  static State get_state(io::BinaryReader& r) {
    State s{};
    if constexpr (k_has_state) s.xi = r.get_vec<D>();
    else (void)r;
    return s;
  }

  // ---- energy
  // Energy a particle taken out during the drift carries: it is past the domain's bound,
  // out of reach of the packing (no springs, only gravity), so its velocity at the end of
  // the step is the drift velocity plus the stepper's remaining kick by gravity.
  double leaver_energy(std::size_t i) const {
    double after = 0;
    if constexpr (requires { Stepper::kick_after_drift; }) after = Stepper::kick_after_drift;
    const Vec<D> v = p_.v[i] + after * dt_ * opt_.gravity;
    return 0.5 * p_.mass[i] * v.squaredNorm() - p_.mass[i] * opt_.gravity.dot(p_.x[i]) +
           0.5 * DimTraits<D>::spin_norm2(p_.w[i]) / p_.inv_inertia[i];
  }

  double particle_energy(std::size_t i) const {
    return 0.5 * p_.mass[i] * p_.v[i].squaredNorm() - p_.mass[i] * opt_.gravity.dot(p_.x[i]);
  }

  double elastic_energy() const {
    double u = 0;
    const ImageShiftsT shifts(opt_.domain);
    const bool periodic = opt_.domain.any_periodic();
    for (std::uint32_t i = 0; i < listed_rows(); ++i)
      for (std::uint32_t q = pairs_.row[i]; q < pairs_.row[i + 1]; ++q) {
        const std::uint32_t j = pairs_.partner[q];
        const Vec<D> xj = periodic ? Vec<D>(p_.x[j] + shifts.shift[pairs_.image[q]]) : p_.x[j];
        const double rs = p_.radius[i] + p_.radius[j];
        const double r = (p_.x[i] - xj).norm();
        if (r >= rs) continue;
        u += law_.template elastic_energy<D>(rs - r, p_.radius[i] * p_.radius[j] / rs, state_at(q));
      }
    for (std::size_t w = 0; w < walls_.size(); ++w)
      for (std::uint32_t i = 0; i < p_.size(); ++i) {
        if (p_.is_fixed(i)) continue;
        const double d = walls_[w].distance(p_.x[i]);
        if (d < p_.radius[i])
          u += wall_law_[w].template elastic_energy<D>(p_.radius[i] - d, p_.radius[i], wall_state_[w][i]);
      }
    return u;
  }

  /// Particles covered by the pair list: those added since the last rebuild (an insertion
  /// batch, or every particle before the first step) have no row yet.
  std::uint32_t listed_rows() const {
    if (!built_) return 0;
    return static_cast<std::uint32_t>(std::min<std::size_t>(pairs_.row.size() - 1, p_.size()));
  }

  State state_at(std::uint32_t q) const {
    if constexpr (k_has_state) return state_[q];
    else { (void)q; return State{}; }
  }

  // ---- contact geometry shared by forces, network and energy
  using Coefficients = typename Law::Coefficients;

  /// Effective mass as LAMMPS computes it: m_i m_j/(m_i + m_j), or the mobile particle's
  /// mass against a fixed one (fix freeze: infinitely heavy).
  double effective_mass(std::size_t i, std::size_t j) const {
    if (p_.inv_mass[i] == 0.0) return p_.mass[j];
    if (p_.inv_mass[j] == 0.0) return p_.mass[i];
    return p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]);
  }
  Coefficients pair_coefficients(std::size_t i, std::size_t j) const {
    const double ri = p_.radius[i], rj = p_.radius[j];
    return law_.coefficients(effective_mass(i, j), ri * rj / (ri + rj));
  }
  // Per-pair data derived from the pair list: the law's coefficients and the first
  // particle of each pair (the force loop walks the pairs without their rows).
  void refresh_coefficients() {
    coef_.resize(pairs_.pair_count());
    owner_.resize(pairs_.pair_count());
    for (std::uint32_t i = 0; i + 1 < pairs_.row.size(); ++i)
      for (std::uint32_t q = pairs_.row[i]; q < pairs_.row[i + 1]; ++q) {
        coef_[q] = pair_coefficients(i, pairs_.partner[q]);
        owner_[q] = i;
      }
  }

  bool pair_kinematics(std::uint32_t i, std::uint32_t j, const Vec<D>& xj,
                       contact::ContactKinematics<D>& k) const {
    const Vec<D> dx = p_.x[i] - xj;
    const double rs = p_.radius[i] + p_.radius[j];
    const double rsq = dx.squaredNorm();
    if (rsq >= rs * rs) return false;
    const double r = std::sqrt(rsq);
    k.n = dx / r;
    k.overlap = rs - r;
    k.v_rel = p_.v[i] - p_.v[j];
    k.w_rel = p_.radius[i] * p_.w[i] + p_.radius[j] * p_.w[j];
    return true;
  }
  bool wall_kinematics(std::size_t w, std::uint32_t i, contact::ContactKinematics<D>& k) const {
    const double d = walls_[w].distance(p_.x[i]);
    if (d >= p_.radius[i]) return false;
    k.n = walls_[w].normal;
    k.overlap = p_.radius[i] - d;
    k.v_rel = p_.v[i];
    k.w_rel = p_.radius[i] * p_.w[i];
    return true;
  }
  Coefficients wall_coefficients(std::size_t w, std::uint32_t i) const {
    return wall_law_[w].coefficients(p_.mass[i], p_.radius[i]);
  }

  // ---- the step
  void setup() {
    if (!dt_checked_) {
      check_time_step();
      dt_checked_ = true;
    }
    if (need_rebuild_ || !built_) rebuild();
    if (!forces_current_) compute_forces(false);
  }

  void step_once() {
    // The drift, then, for each particle, the skin check, the reset of its force to its
    // weight for the coming evaluation, and the copy the force loop reads.
    auto* __restrict x = p_.x.data();
    auto* __restrict f = p_.f.data();
    auto* __restrict tq = p_.torque.data();
    const double* __restrict m = p_.mass.data();
    const double* __restrict im = p_.inv_mass.data();
    const Vec<D> g = opt_.gravity;
    bool past = need_rebuild_;
    if (need_rebuild_) {
      stepper_.initial_integrate(p_, dt_, [&](std::size_t i) {
        f[i] = (im[i] != 0.0 ? m[i] : 0.0) * g;
        tq[i] = DimTraits<D>::zero_spin();
      });
    } else {
      const double lim = 0.25 * opt_.skin * opt_.skin;
      const Vec<D>* __restrict xb = x_build_.data();
      where_.resize(p_.size());
      motion_.resize(p_.size());
      Where* __restrict pk = where_.data();
      Motion* __restrict mo = motion_.data();
      const Vec<D>* __restrict v = p_.v.data();
      const Spin<D>* __restrict w = p_.w.data();
      const double* __restrict rad = p_.radius.data();
      stepper_.initial_integrate(p_, dt_, [&](std::size_t i) {
        past |= !((x[i] - xb[i]).squaredNorm() <= lim);
        f[i] = (im[i] != 0.0 ? m[i] : 0.0) * g;
        tq[i] = DimTraits<D>::zero_spin();
        pk[i] = {x[i], rad[i]};
        mo[i] = {v[i], rad[i] * w[i]};
      });
    }
    if (past) rebuild();  // (it also stops on a non-finite position)
    if (past) pack_particles();  // the rebuild may have moved or removed particles
    compute_forces(true, /*weights_set=*/true);
    if (opt_.sleep.enabled) hold_sleepers();
    stepper_.final_integrate(p_, dt_);
    if (opt_.sleep.enabled) update_sleep();
    ++step_;
    time_ += dt_;
    if (opt_.energy_check_every && step_ % opt_.energy_check_every == 0) check_energy();
    for (auto& o : observers_)
      if (step_ % o.every == 0) o.f(*this);
  }

  [[noreturn]] void blow_up_nan(std::size_t i) const {
    fail("simulation blew up at step ", step_, " (t = ", time_, " s): particle id ", p_.id[i],
         " has a non-finite position or velocity. The time step dt = ", dt_,
         " s is probably too large for this scene; try t_coll/50.");
  }

  void check_energy() {
    const EnergyReport e = energy();
    const double now = e.mechanical();
    // Natural scale: the energy in motion and in springs, or one diameter of fall of every
    // mobile particle, whichever is larger (so a resting packing is not held to zero).
    double mg = 0, dmean = 0;
    std::size_t nm = 0;
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (!p_.is_fixed(i)) {
        mg += p_.mass[i] * opt_.gravity.norm();
        dmean += 2 * p_.radius[i];
        ++nm;
      }
    if (nm == 0) return;
    dmean /= nm;
    const double scale = std::max(e.kinetic() + e.elastic, mg * dmean);
    if (energy_checked_ && now - energy_ref_ > opt_.energy_growth_tolerance * scale) {
      std::size_t worst = 0;
      double vmax = -1;
      for (std::size_t i = 0; i < p_.size(); ++i)
        if (p_.v[i].squaredNorm() > vmax) { vmax = p_.v[i].squaredNorm(); worst = i; }
      fail("simulation blew up at step ", step_, " (t = ", time_, " s): mechanical energy grew by ",
           now - energy_ref_, " J in ", opt_.energy_check_every, " steps (tolerance ",
           opt_.energy_growth_tolerance * scale, " J); fastest particle id ", p_.id[worst], " at ",
           std::sqrt(vmax), " m/s. A dissipative packing cannot gain energy: dt = ", dt_,
           " s is too large for this scene (contacts of many neighbours are stiffer than one); "
           "use a smaller dt.");
    }
    energy_ref_ = energy_checked_ ? std::min(energy_ref_, now) : now;
    energy_checked_ = true;
  }

  // ---- neighbour rebuild with history transfer
  void rebuild() {
    const std::size_t n0 = p_.size();
    // 1. periodic wrap; 2. removal of leavers through `remove` bounds.
    for (auto& xi : p_.x) opt_.domain.wrap(xi);
    std::vector<std::uint32_t> keep;
    bool any_removed = false;
    for (std::size_t i = 0; i < n0; ++i) {
      if (!std::isfinite(p_.x[i].squaredNorm())) blow_up_nan(i);
      if (!p_.is_fixed(i) && opt_.domain.outside(p_.x[i])) {
        if (!any_removed) {
          keep.reserve(n0);
          for (std::size_t k = 0; k < i; ++k) keep.push_back(static_cast<std::uint32_t>(k));
          any_removed = true;
        }
        ++removed_.total;
        removed_.mass += p_.mass[i];
        energy_ref_ -= particle_energy(i);
        removed_energy_ += leaver_energy(i);
        continue;
      }
      if (any_removed) keep.push_back(static_cast<std::uint32_t>(i));
    }
    // 3. spatial sort from time to time (keeps neighbours close in memory).
    const bool sort_now = opt_.sort_every_rebuilds > 0 && ++rebuilds_since_sort_ >= opt_.sort_every_rebuilds;
    if (sort_now) {
      rebuilds_since_sort_ = 0;
      if (!any_removed) {
        keep.resize(n0);
        for (std::size_t k = 0; k < n0; ++k) keep[k] = static_cast<std::uint32_t>(k);
      }
      sort_by_cell(keep);
    }
    if (any_removed || sort_now) {
      apply_reorder(keep);  // also remaps the histories into the new indexing
    }
    // 4. new pair list, histories carried over from the old one (same indexing now).
    neighbor::PairRows fresh;
    const neighbor::SearchInput<D> in{&p_.x, &p_.radius, &p_.inv_mass, opt_.skin, &opt_.domain};
    if (opt_.neighbor == NeighborMethod::cell_list) cells_.build(in, fresh);
    else kdtree_.build(in, fresh);
    if constexpr (k_has_state) {
      std::vector<State> st(fresh.pair_count());
      if (built_) {
        // Particles added since the last build (appended) have no old rows.
        const std::size_t n = std::min(p_.size(), pairs_.row.size() - 1);
        for (std::size_t i = 0; i < n; ++i) {
          std::uint32_t a = pairs_.row[i], ae = pairs_.row[i + 1];
          for (std::uint32_t b = fresh.row[i]; b < fresh.row[i + 1]; ++b) {
            while (a < ae && pairs_.partner[a] < fresh.partner[b]) ++a;
            if (a < ae && pairs_.partner[a] == fresh.partner[b]) st[b] = state_[a];
          }
        }
      }
      state_.swap(st);
    }
    pairs_ = std::move(fresh);
    refresh_coefficients();
    frozen_ok_.assign(pairs_.pair_count(), 0);
    find_wall_candidates(p_.x);
    built_ = true;
    need_rebuild_ = false;
    ++rebuilds_;
    if (has_fresh_) {
      if (opt_.check_insertion_overlap) check_fresh_overlaps();
      has_fresh_ = false;
    }
    x_build_ = p_.x;
  }

  // Mobile particles within r + skin of each wall: the only ones that can touch it before
  // the next rebuild (nobody moves more than skin/2 in between). The others cannot be in
  // contact, so their wall histories are zero.
  // `at` are the positions of the last rebuild (the set depends on nothing else, so a
  // restored checkpoint finds the same one).
  void find_wall_candidates(const std::vector<Vec<D>>& at) {
    wall_near_.resize(walls_.size());
    for (std::size_t wl = 0; wl < walls_.size(); ++wl) {
      auto& near = wall_near_[wl];
      near.clear();
      for (std::uint32_t i = 0; i < p_.size(); ++i) {
        if (p_.is_fixed(i)) continue;
        if (walls_[wl].distance(at[i]) < p_.radius[i] + opt_.skin) near.push_back(i);
        else if constexpr (k_has_state) wall_state_[wl][i] = State{};
      }
    }
  }

  // Reorders particles (keep[k] = old index of new particle k; a subset removes) and maps
  // the pair list and all histories to the new indices, mirroring a history when the
  // pair's order flips.
  void apply_reorder(const std::vector<std::uint32_t>& keep) {
    const std::size_t n_old = p_.size();
    std::vector<std::int64_t> new_of(n_old, -1);
    for (std::size_t k = 0; k < keep.size(); ++k) new_of[keep[k]] = static_cast<std::int64_t>(k);
    p_.reorder(keep);
    gather_u8(asleep_, keep);
    gather_u8(moving_, keep);
    {
      std::vector<std::uint32_t> q;
      q.reserve(keep.size());
      for (auto k : keep) q.push_back(quiet_[k]);
      quiet_.swap(q);
    }
    for (auto& ws : wall_state_) {
      std::vector<State> out;
      out.reserve(keep.size());
      for (auto k : keep) out.push_back(ws[k]);
      ws.swap(out);
    }
    if (!built_) return;
    // Re-express the old list's touching pairs in new indices, sorted, then rebuild rows.
    struct Entry {
      std::uint32_t a, b;
      State s;
      std::uint8_t img;
    };
    std::vector<Entry> e;
    e.reserve(pairs_.pair_count());
    const bool periodic = !pairs_.image.empty();
    // Particles appended since the last build have no rows yet.
    const std::uint32_t rows_old = static_cast<std::uint32_t>(std::min<std::size_t>(n_old, pairs_.row.size() - 1));
    for (std::uint32_t i = 0; i < rows_old; ++i)
      for (std::uint32_t q = pairs_.row[i]; q < pairs_.row[i + 1]; ++q) {
        const auto ni = new_of[i], nj = new_of[pairs_.partner[q]];
        if (ni < 0 || nj < 0) continue;
        State s = state_at(q);
        std::uint8_t img = periodic ? pairs_.image[q] : 0;
        if (ni < nj) {
          e.push_back({static_cast<std::uint32_t>(ni), static_cast<std::uint32_t>(nj), s, img});
        } else {
          e.push_back({static_cast<std::uint32_t>(nj), static_cast<std::uint32_t>(ni), s.mirrored(),
                       mirror_image(img)});
        }
      }
    std::sort(e.begin(), e.end(), [](const Entry& l, const Entry& r) {
      return l.a != r.a ? l.a < r.a : l.b < r.b;
    });
    const std::size_t n = keep.size();
    pairs_.row.assign(n + 1, 0);
    pairs_.partner.resize(e.size());
    if (periodic) pairs_.image.resize(e.size());
    if constexpr (k_has_state) state_.resize(e.size());
    for (std::size_t q = 0; q < e.size(); ++q) {
      ++pairs_.row[e[q].a + 1];
      pairs_.partner[q] = e[q].b;
      if (periodic) pairs_.image[q] = e[q].img;
      if constexpr (k_has_state) state_[q] = e[q].s;
    }
    for (std::size_t i = 0; i < n; ++i) pairs_.row[i + 1] += pairs_.row[i];
    refresh_coefficients();
    frozen_ok_.assign(pairs_.pair_count(), 0);
    std::vector<Vec<D>> xb;
    xb.reserve(n);
    for (std::size_t q = 0; q < n; ++q) xb.push_back(keep[q] < x_build_.size() ? x_build_[keep[q]] : p_.x[q]);
    x_build_.swap(xb);
  }

  bool still(std::size_t i) const { return asleep_[i] != 0 || p_.inv_mass[i] == 0.0; }

  static void gather_u8(std::vector<std::uint8_t>& a, const std::vector<std::uint32_t>& keep) {
    std::vector<std::uint8_t> out;
    out.reserve(keep.size());
    for (auto k : keep) out.push_back(a[k]);
    a.swap(out);
  }

  // Before the kick: a sleeper whose net force grew, or that touches a moving particle,
  // wakes; the others keep zero force (and zero velocity), i.e. they stay where they are.
  void hold_sleepers() {
    for (std::size_t k = 0; k < slot_count_; ++k) {
      const ContactSlot sl = pair_at(slots_[k]);
      if (asleep_[sl.i] && moving_[sl.j]) wake(sl.i);
      if (asleep_[sl.j] && moving_[sl.i]) wake(sl.j);
    }
    const double g = opt_.gravity.norm();
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (!asleep_[i]) continue;
      const double limit = opt_.sleep.wake_force * p_.mass[i] * g;
      if (p_.f[i].squaredNorm() > limit * limit) {
        wake(i);
        continue;
      }
      p_.f[i].setZero();
      p_.torque[i] = DimTraits<D>::zero_spin();
    }
  }
  void wake(std::size_t i) {
    asleep_[i] = 0;
    quiet_[i] = 0;
  }

  // After the kick: who is moving, who has been quiet long enough (with quiet partners).
  void update_sleep() {
    const std::size_t n = p_.size();
    const double v2 = opt_.sleep.speed * opt_.sleep.speed;
    for (std::size_t i = 0; i < n; ++i) {
      if (p_.inv_mass[i] == 0.0 || asleep_[i]) {
        moving_[i] = 0;
        continue;
      }
      const double r = p_.radius[i];
      moving_[i] = !(p_.v[i].squaredNorm() < v2 && r * r * DimTraits<D>::spin_norm2(p_.w[i]) < v2);
    }
    // A particle may sleep only if no contact partner moves, and a sleeper touching a
    // partner that moves now wakes now (so no sleeper is left touching a mover).
    std::vector<std::uint8_t>& blocked = sleep_blocked_;
    blocked.assign(n, 0);
    // (Frozen contacts too: one side may have woken since the force pass.)
    auto visit = [&](const ContactSlot& sl) {
      if (moving_[sl.j]) {
        blocked[sl.i] = 1;
        if (asleep_[sl.i]) wake(sl.i);
      }
      if (moving_[sl.i]) {
        blocked[sl.j] = 1;
        if (asleep_[sl.j]) wake(sl.j);
      }
    };
    for (std::size_t k = 0; k < slot_count_; ++k) visit(pair_at(slots_[k]));
    for (std::size_t k = 0; k < frozen_used_; ++k) visit(frozen_slots_[k]);
    const auto needed = static_cast<std::uint32_t>(std::ceil(opt_.sleep.quiet_time / dt_));
    const double g = opt_.gravity.norm();
    for (std::size_t i = 0; i < n; ++i) {
      if (p_.inv_mass[i] == 0.0 || asleep_[i]) continue;
      // Quiet means slow and near equilibrium: a slow particle can still be out of balance
      // (a stiff contact's slow mode has tiny velocities but large force swings).
      const double limit = opt_.sleep.wake_force * p_.mass[i] * g;
      if (moving_[i] || blocked[i] || p_.f[i].squaredNorm() > limit * limit) {
        quiet_[i] = 0;
        continue;
      }
      if (++quiet_[i] >= needed) {
        // Held still from now on: no velocity, and no force for the next half kick.
        asleep_[i] = 1;
        p_.v[i].setZero();
        p_.w[i] = DimTraits<D>::zero_spin();
        p_.f[i].setZero();
        p_.torque[i] = DimTraits<D>::zero_spin();
      }
    }
  }

  int threads() const {
#if defined(_OPENMP)
    return opt_.threads;
#else
    return 1;
#endif
  }

  static std::uint8_t mirror_image(std::uint8_t code) {
    // Swap digits 1 <-> 2 (+L <-> -L) on every axis.
    int c = code, out = 0, p = 1;
    for (int k = 0; k < D; ++k) {
      const int d = c % 3;
      c /= 3;
      out += p * (d == 1 ? 2 : (d == 2 ? 1 : 0));
      p *= 3;
    }
    return static_cast<std::uint8_t>(out);
  }

  void sort_by_cell(std::vector<std::uint32_t>& order) const {
    // Row-major order of cells of one interaction range: neighbours end up close in memory.
    if (order.empty()) return;
    double rmax = 0;
    Vec<D> lo;
    lo.setConstant(std::numeric_limits<double>::infinity());
    for (auto i : order) {
      rmax = std::max(rmax, p_.radius[i]);
      lo = lo.cwiseMin(p_.x[i]);
    }
    const double inv = 1.0 / (2 * rmax + opt_.skin);
    std::vector<std::pair<std::uint64_t, std::uint32_t>> key;
    key.reserve(order.size());
    for (auto i : order) {
      std::uint64_t k = 0;
      for (int d = D - 1; d >= 0; --d)
        k = (k << 21) | std::min<std::uint64_t>((1u << 21) - 1, static_cast<std::uint64_t>((p_.x[i][d] - lo[d]) * inv));
      key.emplace_back(k, i);
    }
    std::stable_sort(key.begin(), key.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = key[k].second;
  }

  void check_fresh_overlaps() const {
    const ImageShiftsT shifts(opt_.domain);
    const bool periodic = opt_.domain.any_periodic();
    for (std::uint32_t i = 0; i < p_.size(); ++i)
      for (std::uint32_t q = pairs_.row[i]; q < pairs_.row[i + 1]; ++q) {
        const std::uint32_t j = pairs_.partner[q];
        if (p_.id[i] < first_fresh_id_ && p_.id[j] < first_fresh_id_) continue;
        const Vec<D> xj = periodic ? Vec<D>(p_.x[j] + shifts.shift[pairs_.image[q]]) : p_.x[j];
        const double ov = p_.radius[i] + p_.radius[j] - (p_.x[i] - xj).norm();
        if (ov > opt_.insertion_overlap_tolerance * std::min(p_.radius[i], p_.radius[j]))
          fail("overlapping particles at insertion: ids ", p_.id[i], " and ", p_.id[j],
               " overlap by ", ov, " m (", 100 * ov / std::min(p_.radius[i], p_.radius[j]),
               " % of the smaller radius). Place new particles without overlap, or set "
               "options.check_insertion_overlap = false to start from an overlapping packing.");
      }
    for (std::size_t w = 0; w < walls_.size(); ++w)
      for (std::uint32_t i = 0; i < p_.size(); ++i) {
        if (p_.id[i] < first_fresh_id_ || p_.is_fixed(i)) continue;
        const double ov = p_.radius[i] - walls_[w].distance(p_.x[i]);
        if (ov > opt_.insertion_overlap_tolerance * p_.radius[i])
          fail("particle id ", p_.id[i], " overlaps plane wall ", w, " by ", ov, " m at insertion");
      }
  }

  // ---- forces
  void compute_forces(bool update_history, bool weights_set = false) {
    const std::size_t n = p_.size();
    if (!weights_set) pack_particles();
    if (!weights_set)
      for (std::size_t i = 0; i < n; ++i) {
        p_.f[i] = p_.is_fixed(i) ? Vec<D>::Zero() : Vec<D>(p_.mass[i] * opt_.gravity);
        p_.torque[i] = DimTraits<D>::zero_spin();
      }
    const double dt = update_history ? dt_ : 0.0;
    contacts_ = 0;
    worst_overlap_ = 0;
    const bool periodic = opt_.domain.any_periodic();
    const bool ledger = opt_.track_energy && update_history;
    // Each switch gets its own instantiation, so the hot loop carries no test of an option
    // that is off (sleep, the ledger, periodic images).
    auto pairs = [&]<bool Periodic, bool Ledger>() {
      if (opt_.sleep.enabled) pair_forces<Periodic, Ledger, true>(dt);
      else pair_forces<Periodic, Ledger, false>(dt);
    };
    if (ledger) {
      if (periodic) pairs.template operator()<true, true>(); else pairs.template operator()<false, true>();
      wall_forces<true>(dt);
    } else {
      if (periodic) pairs.template operator()<true, false>(); else pairs.template operator()<false, false>();
      wall_forces<false>(dt);
    }
    if (worst_overlap_ > opt_.max_overlap_fraction) overlap_blow_up();
    forces_current_ = true;
  }

  // Pair forces in three passes:
  //   1. find the pairs in contact (and reset the histories of those that are not),
  //   2. evaluate the contacts in batches of SIMD lanes (each writes only its own output
  //      slot and its own history, so batches could run on any thread),
  //   3. add the forces to the particles in pair order (one fixed summation order).
  // The law's kernel is branch-free, so a lane computes exactly what a scalar would.
  struct ContactSlot {
    std::uint32_t i, j, q;
  };
  ContactSlot pair_at(std::uint32_t q) const { return {owner_[q], pairs_.partner[q], q}; }
  // What a contact reads of a particle, in two records: where it is (x, r: all the
  // contact search reads, 32 bytes, two per cache line) and how it moves (v, w: read only
  // for pairs in contact; the spin is kept as r w, the rim speed, which is what a contact
  // adds up). Refreshed in the drift pass; the arrays of the ParticleSet stay the public
  // state.
  struct alignas(32) Where {
    Vec<D> x;
    double r;
  };
  struct Motion {
    Vec<D> v;
    Spin<D> rw;  // radius x angular velocity
  };
  void pack_particles() {
    where_.resize(p_.size());
    motion_.resize(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) {
      where_[i] = {p_.x[i], p_.radius[i]};
      motion_[i] = {p_.v[i], p_.radius[i] * p_.w[i]};
    }
  }

  template <bool Periodic, bool Ledger, bool Sleep>
  void pair_forces(double dt) {
    const ImageShiftsT shifts(opt_.domain);
    // Ledger runs one lane at a time (it needs per-contact energies); same arithmetic.
    constexpr int W = Ledger ? 1 : lanes::k_width;
    using T = std::conditional_t<Ledger, double, lanes::Batch>;
    // W spare slots: the last batch is padded with copies of the last contact, so the
    // gather needs no bounds test.
    if (slots_.size() < pairs_.pair_count() + W) slots_.resize(pairs_.pair_count() + W);
    frozen_used_ = 0;
    if constexpr (Sleep) {
      frozen_f_.resize(pairs_.pair_count());
      if constexpr (Law::frictional) frozen_t_.resize(pairs_.pair_count());
      frozen_ok_.resize(pairs_.pair_count(), 0);
    }
    std::uint32_t* __restrict slot = slots_.data();
    std::size_t nc = 0;
    // 3D without the ledger: the pairs out of contact are listed, reset after the search.
    constexpr bool list_misses = k_has_state && !(Ledger || D == 2);
    if (list_misses && misses_.size() < pairs_.pair_count() + 1) misses_.resize(pairs_.pair_count() + 1);
    [[maybe_unused]] std::uint32_t* __restrict miss = misses_.data();
    [[maybe_unused]] std::size_t nm = 0;
    const Where* __restrict pk = where_.data();
    const std::uint32_t* __restrict partner = pairs_.partner.data();
    const std::uint8_t* __restrict image = Periodic ? pairs_.image.data() : nullptr;
    // Hoisted: through state_ the compiler reloads its base pointer after every store
    // (10 % of this function's samples in 3D).
    State* __restrict history = k_has_state ? state_.data() : nullptr;
    // (Testing the candidates four at a time on transposed records cut the instructions by
    // 10 % but not the time: measured, dropped.)
    const std::uint32_t* __restrict row = pairs_.row.data();
    const std::uint32_t n = static_cast<std::uint32_t>(p_.size());
    for (std::uint32_t i = 0; i < n; ++i) {
      const Vec<D> xi = pk[i].x;
      const double ri = pk[i].r;
      for (std::uint32_t q = row[i]; q < row[i + 1]; ++q) {
        const std::uint32_t j = partner[q];
        Vec<D> dx = xi - pk[j].x;
        if constexpr (Periodic) dx -= shifts.shift[image[q]];
        const double rs = ri + pk[j].r;
        const bool touching = dx.squaredNorm() < rs * rs;
        if (Sleep && touching) {
          // Two still particles (asleep or fixed): reuse the force they had.
          if (still(i) && still(j) && frozen_ok_[q]) {
            p_.f[i] += frozen_f_[q];
            p_.f[j] -= frozen_f_[q];
            if constexpr (Law::frictional) {
              p_.torque[i] -= pk[i].r * frozen_t_[q];
              p_.torque[j] -= pk[j].r * frozen_t_[q];
            }
            if (frozen_slots_.size() <= frozen_used_) frozen_slots_.resize(frozen_used_ + 1024);
            frozen_slots_[frozen_used_++] = {i, j, q};
            continue;
          }
          frozen_ok_[q] = 0;
        }
        // Measured on the benchmark scenes (docs/performance.md): branch-free pays in 3D
        // (the branch: -18 %), the branch pays in 2D (branch-free: -33 %).
        if constexpr (Ledger || D == 2) {
          if (touching) slot[nc++] = q;
          else if constexpr (k_has_state) {
            // (Booked only with the ledger on: a running sum in memory is a chain of
            // store-to-load waits through every pair out of contact.)
            if constexpr (Ledger) ledger_.tangential += law_.template released_energy<D>(history[q]);
            history[q] = State{};
          }
        } else {
          // Branch-free: always write the slot, count it only when touching; the pairs out
          // of contact go to a second list, whose histories are reset after the loop (as
          // LAMMPS does on separation). (Multiplying every history by `touching` here read
          // and wrote 24 bytes a candidate: the list is 2-3 % faster, same bits.)
          slot[nc] = q;
          nc += touching;
          if constexpr (list_misses) {
            miss[nm] = q;
            nm += !touching;
          }
        }
      }
    }
    if constexpr (list_misses)
      for (std::size_t k = 0; k < nm; ++k) history[miss[k]] = State{};
    if (nc)
      for (int l = 0; l < W; ++l) slot[nc + l] = slot[nc - 1];
    contacts_ += nc + frozen_used_;
    slot_count_ = nc;
    if (threads() == 1 || Ledger) {
      // One thread: each batch adds its forces right away, in contact order, which is the
      // order of pass 3, so the bits are the same either way.
      // Full batches with the lane count known at compile time (the write-back loops
      // unroll without a test per lane), then the short last one.
      std::size_t b = 0;
      for (; b + W <= nc; b += W) evaluate_batch<T, W, Periodic, Ledger, Sleep, true, true>(b, W, shifts, dt);
      if (b < nc) evaluate_batch<T, W, Periodic, Ledger, Sleep, true, false>(b, nc - b, shifts, dt);
      return;
    }
    out_f_.resize(nc);
    out_ov_.resize(nc);
    if constexpr (Law::frictional) out_t_.resize(2 * nc);
    const std::int64_t nb = static_cast<std::int64_t>((nc + W - 1) / W);
#if defined(_OPENMP)
#pragma omp parallel for schedule(static) num_threads(threads())
#endif
    for (std::int64_t bb = 0; bb < nb; ++bb) {
      const std::size_t b = static_cast<std::size_t>(bb) * W;
      evaluate_batch<T, W, Periodic, Ledger, Sleep, false, false>(b, std::min<std::size_t>(W, nc - b), shifts, dt);
    }
    auto* __restrict f = p_.f.data();
    auto* __restrict tq = p_.torque.data();
    const double frac = opt_.max_overlap_fraction;
    for (std::size_t k = 0; k < nc; ++k) {
      const ContactSlot sl = pair_at(slots_[k]);
      f[sl.i] += out_f_[k];
      f[sl.j] -= out_f_[k];
      if constexpr (Law::frictional) {
        tq[sl.i] -= out_t_[2 * k];
        tq[sl.j] -= out_t_[2 * k + 1];
      }
      if (out_ov_[k] > frac) note_overlap(out_ov_[k], sl.i, sl.j);
    }
  }

  // What a batch gathers besides the law's inputs (LaneContact): the branch vector x_i - x_j
  // and the two radii.
  template <class T>
  struct BatchGeometry {
    T dx[D], ri, rj;
  };

  // With AVX and 4 lanes the gather and the write-back move whole records as vectors
  // (lanes_x86.hpp).
  template <class T, int W>
  static constexpr bool k_whole_records =
      lanes::x86::k_enabled && W == 4 && std::is_same_v<T, lanes::Batch> && sizeof(Where) == 32 &&
      sizeof(Motion) == (D == 2 ? 32 : 48) && (!k_has_state || sizeof(State) == D * sizeof(double));

#if defined(__AVX__)
  // The gather of four contacts: per contact one vector load of each particle's Where
  // (x, r) and Motion (v, r w) records, the differences and sums taken on whole rows, then
  // 4 x 4 transposes into the lanes. The same operations in the same order as the
  // element-wise gather, so the same bits.
  template <bool Periodic>
  GRAINLINE_INLINE void gather4(std::size_t b, const ImageShiftsT& shifts, BatchGeometry<lanes::Batch>& g,
                                contact::LaneContact<lanes::Batch, D>& c) const {
    using T = lanes::Batch;
    namespace x86 = lanes::x86;
    const std::uint32_t* __restrict slots = slots_.data() + b;
    const std::uint32_t* __restrict owner = owner_.data();
    const std::uint32_t* __restrict partner = pairs_.partner.data();
    const double* __restrict pk = reinterpret_cast<const double*>(where_.data());
    const double* __restrict mo = reinterpret_cast<const double*>(motion_.data());
    const double* __restrict coef = reinterpret_cast<const double*>(coef_.data());
    const double* __restrict state = k_has_state ? reinterpret_cast<const double*>(state_.data()) : nullptr;
    const std::uint8_t* __restrict image = Periodic ? pairs_.image.data() : nullptr;
    constexpr std::size_t where_len = sizeof(Where) / sizeof(double), motion_len = sizeof(Motion) / sizeof(double);
    constexpr std::size_t coef_len = sizeof(Coefficients) / sizeof(double);
    // The lane of the radius in a Where row and of the (first) spin in a Motion row.
    constexpr int r_lane = D, w_lane = D;
    __m256d e[4], m[4];
    [[maybe_unused]] __m128d h[4];
    const double *pj[4], *cq[4], *sq[4];
    for (int l = 0; l < 4; ++l) {
      const std::uint32_t q = slots[l], i = owner[q], j = partner[q];
      const __m256d Pi = _mm256_load_pd(pk + where_len * i);
      pj[l] = pk + where_len * j;
      __m256d d = _mm256_sub_pd(Pi, _mm256_load_pd(pj[l]));
      if constexpr (Periodic) d = _mm256_sub_pd(d, _mm256_load_pd(shifts.padded[image[q]]));
      e[l] = _mm256_blend_pd(d, Pi, 1 << r_lane);  // x_i - x_j, r_i
      const double* mi = mo + motion_len * i;
      const double* mj = mo + motion_len * j;
      const __m256d Mi = _mm256_loadu_pd(mi), Mj = _mm256_loadu_pd(mj);
      m[l] = _mm256_blend_pd(_mm256_sub_pd(Mi, Mj), _mm256_add_pd(Mi, Mj), 1 << w_lane);  // v_i - v_j, r w sum
      if constexpr (D == 3) h[l] = _mm_add_pd(_mm_loadu_pd(mi + 4), _mm_loadu_pd(mj + 4));
      cq[l] = coef + coef_len * q;
      sq[l] = k_has_state ? state + D * q : nullptr;
    }
    x86::transpose4(e[0], e[1], e[2], e[3]);
    x86::transpose4(m[0], m[1], m[2], m[3]);
    for (int a = 0; a < D; ++a) {
      g.dx[a] = T(e[a]);
      c.v[a] = T(m[a]);
    }
    g.ri = T(e[r_lane]);
    c.w[0] = T(m[w_lane]);
    if constexpr (D == 3) {
      __m256d wy, wz;
      x86::columns2(h[0], h[1], h[2], h[3], wy, wz);
      c.w[1] = T(wy);
      c.w[2] = T(wz);
    }
    g.rj = T(x86::load_column1(pj[0] + r_lane, pj[1] + r_lane, pj[2] + r_lane, pj[3] + r_lane));
    __m256d c0, c1;
    x86::load_columns2(cq[0], cq[1], cq[2], cq[3], c0, c1);
    c.cn = T(c0);
    c.ct = T(c1);
    if constexpr (Law::spring_type::needs_r_eff)
      c.r_eff = T(x86::load_column1(cq[0] + 2, cq[1] + 2, cq[2] + 2, cq[3] + 2));
    else c.r_eff = T(0.0);
    if constexpr (k_has_state) {
      __m256d x0, x1;
      x86::load_columns2(sq[0], sq[1], sq[2], sq[3], x0, x1);
      c.xi[0] = T(x0);
      c.xi[1] = T(x1);
      if constexpr (D == 3) c.xi[2] = T(x86::load_column1(sq[0] + 2, sq[1] + 2, sq[2] + 2, sq[3] + 2));
    } else {
      for (int a = 0; a < D; ++a) c.xi[a] = T(0.0);
    }
  }

  // The write-back of four contacts on one thread (no sleep): the lanes turned back into
  // per-contact rows and added to the particles as vectors, in the same order (contact by
  // contact: f_i, f_j, the torques, the history) as the element-wise loop.
  template <bool Full>
  GRAINLINE_INLINE void scatter4(std::size_t b, std::size_t count, const lanes::Batch (&fo)[D],
                                 const lanes::Batch (&ti)[D == 2 ? 1 : 3], const lanes::Batch (&tj)[D == 2 ? 1 : 3],
                                 const lanes::Batch (&xo)[D], const lanes::Batch& ov, const lanes::Batch& rm,
                                 bool deep) {
    namespace x86 = lanes::x86;
    const std::uint32_t* __restrict slots = slots_.data() + b;
    const std::uint32_t* __restrict owner = owner_.data();
    const std::uint32_t* __restrict partner = pairs_.partner.data();
    double* __restrict fp = reinterpret_cast<double*>(p_.f.data());
    double* __restrict tp = reinterpret_cast<double*>(p_.torque.data());
    double* __restrict state = k_has_state ? reinterpret_cast<double*>(state_.data()) : nullptr;
    const double frac = opt_.max_overlap_fraction;
    const std::size_t n = Full ? 4 : count;
    auto overlap_guard = [&](std::size_t l, std::uint32_t i, std::uint32_t j) {
      if (deep && ov[l] > frac * rm[l]) note_overlap(ov[l] / rm[l], i, j);
    };
    if constexpr (D == 3) {
      // Columns in, rows (x, y, z, 0) of each contact out.
      auto rows = [](const lanes::Batch (&col)[3], __m256d (&r)[4]) {
        r[0] = static_cast<__m256d>(col[0]);
        r[1] = static_cast<__m256d>(col[1]);
        r[2] = static_cast<__m256d>(col[2]);
        r[3] = _mm256_setzero_pd();
        x86::transpose4(r[0], r[1], r[2], r[3]);
      };
      __m256d F[4], Ti[4], Tj[4], X[4];
      rows(fo, F);
      if constexpr (Law::frictional) {
        rows(ti, Ti);
        rows(tj, Tj);
      }
      if constexpr (k_has_state) rows(xo, X);
      for (std::size_t l = 0; l < n; ++l) {
        const std::uint32_t q = slots[l], i = owner[q], j = partner[q];
        x86::add3(fp + 3 * i, F[l]);
        x86::sub3(fp + 3 * j, F[l]);
        if constexpr (Law::frictional) {
          x86::sub3(tp + 3 * i, Ti[l]);
          x86::sub3(tp + 3 * j, Tj[l]);
        }
        if constexpr (k_has_state) x86::store3(state + 3 * q, X[l]);
        overlap_guard(l, i, j);
      }
    } else {
      __m128d F[4], X[4];
      x86::rows2(static_cast<__m256d>(fo[0]), static_cast<__m256d>(fo[1]), F);
      if constexpr (k_has_state) x86::rows2(static_cast<__m256d>(xo[0]), static_cast<__m256d>(xo[1]), X);
      for (std::size_t l = 0; l < n; ++l) {
        const std::uint32_t q = slots[l], i = owner[q], j = partner[q];
        _mm_store_pd(fp + 2 * i, _mm_add_pd(_mm_load_pd(fp + 2 * i), F[l]));
        _mm_store_pd(fp + 2 * j, _mm_sub_pd(_mm_load_pd(fp + 2 * j), F[l]));
        if constexpr (Law::frictional) {
          tp[i] -= ti[0][l];
          tp[j] -= tj[0][l];
        }
        if constexpr (k_has_state) _mm_store_pd(state + 2 * q, X[l]);
        overlap_guard(l, i, j);
      }
    }
  }
#else
  template <bool Periodic>
  void gather4(std::size_t, const ImageShiftsT&, BatchGeometry<lanes::Batch>&,
               contact::LaneContact<lanes::Batch, D>&) const {}
  template <bool Full, class B, class Sp>
  void scatter4(std::size_t, std::size_t, const B&, const Sp&, const Sp&, const B&, const lanes::Batch&,
                const lanes::Batch&, bool) {}
#endif

  // Contacts b .. b+count-1 of slots_ in the lanes of T (count <= W; missing lanes read
  // the padding copies of the last contact and are not written back).
  template <class T, int W, bool Periodic, bool Ledger, bool Sleep, bool Accumulate, bool Full>
  GRAINLINE_INLINE void evaluate_batch(std::size_t b, std::size_t count_, const ImageShiftsT& shifts, double dt) {
    const std::size_t count = Full ? W : count_;
    constexpr int S = contact::LaneContact<T, D>::spin_dim;
    const std::uint32_t* __restrict slots = slots_.data();
    const std::uint32_t* __restrict owner = owner_.data();
    const std::uint32_t* __restrict partner = pairs_.partner.data();
    State* __restrict state = k_has_state ? state_.data() : nullptr;
    BatchGeometry<T> g;
    contact::LaneContact<T, D> c;
    if constexpr (k_whole_records<T, W>) {
      gather4<Periodic>(b, shifts, g, c);
    } else {
      // Element by element: each contact's values to its lane of a staging array.
      alignas(64) double dx[D][W], vr[D][W], wr[S][W], ra[W], rb[W], cn[W], ct[W], re[W], xi[D][W];
      const Where* __restrict pk = where_.data();
      const Motion* __restrict mo = motion_.data();
      const Coefficients* __restrict coef = coef_.data();
      const std::uint8_t* __restrict image = Periodic ? pairs_.image.data() : nullptr;
      for (int l = 0; l < W; ++l) {
        const ContactSlot sl{owner[slots[b + l]], partner[slots[b + l]], slots[b + l]};
        const Where& pi = pk[sl.i];
        const Where& pj = pk[sl.j];
        const Motion& mi = mo[sl.i];
        const Motion& mj = mo[sl.j];
        Vec<D> d = pi.x - pj.x;
        if constexpr (Periodic) d -= shifts.shift[image[sl.q]];
        const Vec<D> vv = mi.v - mj.v;
        for (int a = 0; a < D; ++a) {
          dx[a][l] = d[a];
          vr[a][l] = vv[a];
        }
        if constexpr (D == 2) wr[0][l] = mi.rw + mj.rw;
        else {
          const Vec3 ws = mi.rw + mj.rw;
          for (int a = 0; a < 3; ++a) wr[a][l] = ws[a];
        }
        ra[l] = pi.r;
        rb[l] = pj.r;
        const auto& cf = coef[sl.q];
        cn[l] = cf.cn;
        ct[l] = cf.ct;
        if constexpr (Law::spring_type::needs_r_eff) re[l] = cf.r_eff;
        else re[l] = 0;
        for (int a = 0; a < D; ++a) {
          if constexpr (k_has_state) xi[a][l] = state[sl.q].xi[a];
          else xi[a][l] = 0;
        }
      }
      auto load = [](const double* p) {
        if constexpr (std::is_same_v<T, double>) return *p;
        else return T(p, lanes::stdx::vector_aligned);
      };
      for (int a = 0; a < D; ++a) {
        g.dx[a] = load(dx[a]);
        c.v[a] = load(vr[a]);
        c.xi[a] = load(xi[a]);
      }
      for (int a = 0; a < S; ++a) c.w[a] = load(wr[a]);
      g.ri = load(ra);
      g.rj = load(rb);
      c.cn = load(cn);
      c.ct = load(ct);
      c.r_eff = load(re);
    }
    T rsq = T(0.0);
    for (int a = 0; a < D; ++a) rsq += g.dx[a] * g.dx[a];
    const T r = lanes::sqrt(rsq);
    const T rinv = T(1.0) / r;
    for (int a = 0; a < D; ++a) c.n[a] = g.dx[a] * rinv;
    const T ri = g.ri, rj = g.rj;
    c.overlap = (ri + rj) - r;
    [[maybe_unused]] double u_before = 0;
    if constexpr (Ledger && Law::frictional)
      u_before = 0.5 * Law::spring_type::scale(c.overlap, c.r_eff) * law_.params().kt *
                 (c.xi[0] * c.xi[0] + c.xi[1] * c.xi[1] + (D == 3 ? c.xi[D - 1] * c.xi[D - 1] : 0.0));
    law_.template kernel<T, D>(c, dt);
    // Results: the force on i, the torques r_i n x F_t and r_j n x F_t (subtracted from
    // both), the new history.
    T ft_n[S], fo_l[D], ti_l[S], tj_l[S];
    if constexpr (D == 2) ft_n[0] = c.n[0] * c.ft[1] - c.n[1] * c.ft[0];
    else {
      ft_n[0] = c.n[1] * c.ft[2] - c.n[2] * c.ft[1];
      ft_n[1] = c.n[2] * c.ft[0] - c.n[0] * c.ft[2];
      ft_n[2] = c.n[0] * c.ft[1] - c.n[1] * c.ft[0];
    }
    for (int a = 0; a < D; ++a) fo_l[a] = c.fn * c.n[a] + c.ft[a];
    if constexpr (Law::frictional)
      for (int a = 0; a < S; ++a) {
        ti_l[a] = ri * ft_n[a];
        tj_l[a] = rj * ft_n[a];
      }
    const double frac = opt_.max_overlap_fraction;
    const T rmin = lanes::min(ri, rj);
    // The overlap guard looks at single contacts only when some lane is past the limit.
    const bool deep = lanes::any(c.overlap > T(frac) * rmin);
    if constexpr (k_whole_records<T, W> && Accumulate && !Sleep) {
      scatter4<Full>(b, count, fo_l, ti_l, tj_l, c.xi, c.overlap, rmin, deep);
      return;
    }
    // Element by element: through staging arrays to each contact.
    alignas(64) double fo[D][W], ti[S][W], tj[S][W], xo[D][W], ov[W], rm[W];
    auto store = [](const T& v, double* p) {
      if constexpr (std::is_same_v<T, double>) *p = v;
      else v.copy_to(p, lanes::stdx::vector_aligned);
    };
    for (int a = 0; a < D; ++a) {
      store(fo_l[a], fo[a]);
      store(c.xi[a], xo[a]);
    }
    [[maybe_unused]] alignas(64) double tn[S][W];
    if constexpr (Law::frictional)
      for (int a = 0; a < S; ++a) {
        store(ti_l[a], ti[a]);
        store(tj_l[a], tj[a]);
        if constexpr (Sleep) store(ft_n[a], tn[a]);
      }
    store(c.overlap, ov);
    store(rmin, rm);
    Vec<D>* __restrict of = Accumulate ? nullptr : out_f_.data();
    Spin<D>* __restrict ot = Law::frictional && !Accumulate ? out_t_.data() : nullptr;
    Vec<D>* __restrict fp = p_.f.data();
    Spin<D>* __restrict tp = p_.torque.data();
    for (std::size_t l = 0; l < count; ++l) {
      const ContactSlot sl{owner[slots[b + l]], partner[slots[b + l]], slots[b + l]};
      Vec<D> fv;
      for (int a = 0; a < D; ++a) fv[a] = fo[a][l];
      Spin<D> tvi, tvj;
      if constexpr (D == 2) {
        tvi = ti[0][l];
        tvj = tj[0][l];
      } else {
        tvi = Vec3(ti[0][l], ti[1][l], ti[2][l]);
        tvj = Vec3(tj[0][l], tj[1][l], tj[2][l]);
      }
      if constexpr (Sleep) {
        if (still(sl.i) && still(sl.j)) {
          frozen_f_[sl.q] = fv;
          if constexpr (Law::frictional) {
            if constexpr (D == 2) frozen_t_[sl.q] = tn[0][l];
            else frozen_t_[sl.q] = Vec3(tn[0][l], tn[1][l], tn[2][l]);
          }
          frozen_ok_[sl.q] = 1;
        }
      }
      if constexpr (Accumulate) {
        fp[sl.i] += fv;
        fp[sl.j] -= fv;
        if constexpr (Law::frictional) {
          tp[sl.i] -= tvi;
          tp[sl.j] -= tvj;
        }
      } else {
        of[b + l] = fv;
        if constexpr (Law::frictional) {
          ot[2 * (b + l)] = tvi;
          ot[2 * (b + l) + 1] = tvj;
        }
      }
      if constexpr (k_has_state)
        for (int a = 0; a < D; ++a) state[sl.q].xi[a] = xo[a][l];
      if constexpr (Accumulate) {
        if (deep && ov[l] > frac * rm[l]) note_overlap(ov[l] / rm[l], sl.i, sl.j);
      } else {
        out_ov_[b + l] = ov[l] / rm[l];  // checked in the serial pass (no shared writes here)
      }
    }
    if constexpr (Ledger) {
      double vn = 0;
      for (int a = 0; a < D; ++a) vn += c.v[a] * c.n[a];
      const double scale = Law::spring_type::scale(c.overlap, c.r_eff);
      ledger_.normal_dashpot += scale * c.cn * vn * vn * dt;
      if constexpr (Law::frictional) {
        double xi2 = 0, pw = 0;
        for (int a = 0; a < D; ++a) {
          xi2 += c.xi[a] * c.xi[a];
          pw += c.ft[a] * c.vtr[a];
        }
        ledger_.tangential += -pw * dt - (0.5 * scale * law_.params().kt * xi2 - u_before);
      }
    }
  }

  template <bool Ledger>
  void wall_forces(double dt) {
    const std::size_t n = p_.size();
    (void)n;
    for (std::size_t wl = 0; wl < walls_.size(); ++wl) {
      const auto& law = wall_law_[wl];
      auto& st = wall_state_[wl];
      for (const std::uint32_t i : wall_near_[wl]) {
        contact::ContactKinematics<D> k;
        if (!wall_kinematics(wl, i, k)) {
          if constexpr (k_has_state) {
            if constexpr (Ledger) ledger_.tangential += law.template released_energy<D>(st[i]);
            st[i] = State{};
          }
          continue;
        }
        const auto F = law.template evaluate<D, Ledger>(k, wall_coefficients(wl, i), st[i], dt, &ledger_);
        p_.f[i] += F.fn * k.n + F.ft;
        if constexpr (Law::frictional) p_.torque[i] -= p_.radius[i] * DimTraits<D>::cross(k.n, F.ft);
        ++contacts_;
        if (k.overlap > opt_.max_overlap_fraction * p_.radius[i])
          note_overlap(k.overlap / p_.radius[i], i, std::numeric_limits<std::size_t>::max() - wl);
      }
    }
  }

  void note_overlap(double ratio, std::size_t i, std::size_t j) {
    if (ratio > worst_overlap_) {
      worst_overlap_ = ratio;
      worst_i_ = i;
      worst_j_ = j;
    }
  }

  [[noreturn]] void overlap_blow_up() const {
    const bool wall = worst_j_ >= p_.size();
    fail("simulation blew up at step ", step_, " (t = ", time_, " s): particle id ", p_.id[worst_i_],
         wall ? " and a plane wall" : " and particle id ", wall ? std::string() : std::to_string(p_.id[worst_j_]),
         " overlap by ", 100 * worst_overlap_, " % of the smaller radius (limit ",
         100 * opt_.max_overlap_fraction, " %). Either dt = ", dt_,
         " s is too large (the integration is unstable) or the contact is too soft for the "
         "impact speeds of this scene.");
  }

  Law law_;
  std::vector<Law> wall_law_;
  Options opt_;
  Stepper stepper_{};
  double dt_ = 0;
  double time_ = 0;
  std::uint64_t step_ = 0;
  std::uint64_t next_id_ = 0;
  ParticleSet<D> p_;
  std::vector<PlaneWall<D>> walls_;
  std::vector<std::vector<State>> wall_state_;
  std::vector<std::vector<std::uint32_t>> wall_near_;  // per wall: candidates for contact
  neighbor::PairRows pairs_;
  std::vector<State> state_;
  std::vector<Coefficients> coef_;  // per pair, refreshed with the list
  // Pair index q of each contact of the current force evaluation (one word per contact:
  // its i and j are owner_[q] and the partner list's q-th entry; writing the three of them
  // cost 9 instructions a candidate in 3D).
  std::vector<std::uint32_t> slots_;
  std::vector<std::uint32_t> misses_;  // 3D: candidate pairs out of contact this step
  std::vector<std::uint32_t> owner_;  // first particle i of each candidate pair q
  std::vector<Where> where_;        // x, r of every particle for the force loop
  std::vector<Motion> motion_;      // v, w of every particle for the force loop
  std::vector<Vec<D>> out_f_;       // force on i of each contact
  std::vector<Spin<D>> out_t_;      // r_i n x F_t, r_j n x F_t of each contact
  std::vector<double> out_ov_;      // overlap / smaller radius of each contact
  // Settled-work skipping (SleepOptions): per particle, per pair.
  std::vector<std::uint8_t> asleep_, moving_, sleep_blocked_;
  std::vector<std::uint32_t> quiet_;
  std::vector<Vec<D>> frozen_f_;
  std::vector<Spin<D>> frozen_t_;
  std::vector<std::uint8_t> frozen_ok_;
  std::size_t frozen_used_ = 0;
  std::size_t slot_count_ = 0;  // pair contacts evaluated at the last force pass
  std::vector<ContactSlot> frozen_slots_;  // pair contacts reused at the last force pass
  std::vector<Vec<D>> x_build_;
  neighbor::CellList<D> cells_;
  neighbor::KdTreeSearch<D> kdtree_;
  bool built_ = false;
  bool need_rebuild_ = true;
  bool forces_current_ = false;
  bool dt_checked_ = false;
  bool has_fresh_ = false;
  std::uint64_t first_fresh_id_ = 0;
  std::uint32_t rebuilds_since_sort_ = 0;
  std::uint64_t rebuilds_ = 0;
  std::size_t contacts_ = 0;
  double worst_overlap_ = 0;
  std::size_t worst_i_ = 0, worst_j_ = 0;
  RemovedCount removed_;
  double energy_ref_ = 0;
  bool energy_checked_ = false;
  contact::DissipationLedger ledger_;
  double removed_energy_ = 0;  // J, mechanical energy of removed particles
  Rng rng_{0x5EED};
  std::vector<ObserverEntry> observers_;
};

}  // namespace grainline
