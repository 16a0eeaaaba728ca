#pragma once
// Simulation<D, Law, Stepper>: a DEM run of D-dimensional grains under gravity, the one
// public face of the engine. It owns the particles and the run; each job is a part of
// its own (engine/):
//   options.hpp         what a simulation is told and what it reports
//   contact_store.hpp   candidate pairs, histories, coefficients; rebuild and reorder
//   pair_forces.hpp     the pair-force loop over the law's kernel (batches of SIMD lanes)
//   batch.hpp           moving contacts into lanes and back (element-wise; AVX in batch_x86.hpp)
//   wall_contacts.hpp   plane walls: their laws, histories and candidates
//   sleep.hpp           skipping settled work (SleepOptions)
//   stability_guard.hpp refusing a bad dt, stopping a run that blew up, with the reason
//   checkpoint.hpp      save and restore the whole state, bit for bit
//   contact_view.hpp    every contact now (network(), energy, insertion overlaps)
//   move_allowance.hpp  how far each particle may move before a rebuild (free flight)
//   rebuild_order.hpp   who leaves at a rebuild, and the spatial sort
//   integration.hpp     the stepper over the particles that move (still ones skipped)
//   drift_bookkeeping.hpp  after the drift: skin check, weights, the pair loop's records
//
// One step, in the order of LAMMPS `run` with `fix nve/sphere` (SPEC §3a):
//   initial_integrate  (v += dt/2 f/m, x += dt v, w += dt/2 T/I for velocity Verlet)
//   rebuild neighbours if a particle moved more than its allowance (removing leavers)
//   forces             (gravity, pairs, walls; histories updated)
//   final_integrate    (v += dt/2 f/m, w += dt/2 T/I)
//   guard checks, observers
//
// State is read through particles() (never changes anything) and changed through named
// operations that say what they invalidate (set_velocity, set_spin, add_particle,
// remove_particles_if, reorder_particles); particles_mut() remains for bulk edits and
// always marks the forces stale.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "grainline/boundary/domain.hpp"
#include "grainline/boundary/plane_wall.hpp"
#include "grainline/contact/lanes.hpp"
#include "grainline/contact/spring_dashpot.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/engine/checkpoint.hpp"
#include "grainline/engine/contact_store.hpp"
#include "grainline/engine/contact_view.hpp"
#include "grainline/engine/drift_bookkeeping.hpp"
#include "grainline/engine/integration.hpp"
#include "grainline/engine/move_allowance.hpp"
#include "grainline/engine/options.hpp"
#include "grainline/engine/pair_forces.hpp"
#include "grainline/engine/rebuild_order.hpp"
#include "grainline/engine/records.hpp"
#include "grainline/engine/sleep.hpp"
#include "grainline/engine/stability_guard.hpp"
#include "grainline/engine/wall_contacts.hpp"
#include "grainline/integrate/steppers.hpp"
#include "grainline/neighbor/cell_list.hpp"
#include "grainline/neighbor/kdtree_search.hpp"
#include "grainline/network/contact_network.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline {

/// A DEM simulation: particles (mobile bulk grains, fixed base and wall grains), plane
/// walls, one contact law for pairs (each wall has its own parameters), a stepper, and
/// the options. Units are SI. Same inputs and seed, same bits, for every lane width and
/// instruction set. One thread per run (ensembles of runs use the cores).
template <int D, class Law = contact::HookeHistory, class Stepper = integrate::VelocityVerlet>
class Simulation {
  static_assert(D == 2 || D == 3, "grainline simulates 2D and 3D packings");
  static_assert(integrate::Stepper<Stepper, D>, "Stepper must model grainline::integrate::Stepper");

 public:
  using State = typename Law::template State<D>;
  using Options = SimulationOptions<D>;
  using Observer = std::function<void(const Simulation&)>;
  using law_type = Law;
  using stepper_type = Stepper;
  static constexpr bool k_has_state = !std::is_empty_v<State>;
  static constexpr int dim = D;

  Simulation(const Law& law, double dt, const Options& opt = {}) : law_(law), opt_(opt) {
    require(std::isfinite(dt) && dt > 0, "time step dt = ", dt, " s must be finite and > 0");
    require(std::isfinite(opt.skin) && opt.skin >= 0, "skin ", opt.skin, " must be >= 0");
    require(all_finite<D>(opt.gravity), "gravity must be finite");
    require(opt.density > 0 && std::isfinite(opt.density), "density ", opt.density, " must be > 0");
    require(opt.max_overlap_fraction > 0, "max_overlap_fraction must be > 0");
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
    walls_.add_particle();
    sleep_.add_particle();
    dt_checked_ = false;
    need_rebuild_ = true;
    if (!p_.is_fixed(i)) energy_guard_.reference += particle_energy(i);
    return i;
  }

  /// Mass the simulation gives a particle of this radius.
  double default_mass(double radius) const {
    if (D == 2 && opt_.shape2d == Shape2D::disc) return opt_.density * k_pi * radius * radius * (2 * radius);
    return sphere_mass(radius, opt_.density);
  }

  void add_wall(const PlaneWall<D>& w) {
    walls_.add(w, p_.size());
    dt_checked_ = false;
    forces_current_ = false;
    need_rebuild_ = true;
  }

  /// Sets a mobile particle's velocity (m/s). Invalidates the forces (the dashpots see
  /// velocities): the next run() re-evaluates them before its first step.
  void set_velocity(std::size_t i, const Vec<D>& v) {
    check_index(i, "set_velocity");
    require(all_finite<D>(v), "set_velocity: the velocity of particle id ", p_.id[i], " must be finite");
    if (p_.is_fixed(i)) return;  // fixed particles stay at rest (fix freeze)
    energy_guard_.reference += 0.5 * p_.mass[i] * (v.squaredNorm() - p_.v[i].squaredNorm());
    p_.v[i] = v;
    forces_current_ = false;
  }
  /// Sets a mobile particle's angular velocity (rad/s; a scalar in 2D). Invalidates the
  /// forces (friction sees the spin).
  void set_spin(std::size_t i, const Spin<D>& w) {
    check_index(i, "set_spin");
    require(std::isfinite(DimTraits<D>::spin_norm2(w)), "set_spin: the spin of particle id ", p_.id[i],
            " must be finite");
    if (p_.is_fixed(i)) return;
    p_.w[i] = w;
    forces_current_ = false;
  }

  /// Removes every mobile or fixed particle for which pred(particles, index) is true
  /// (e.g. opening a hopper gate). Returns how many were removed.
  template <class Pred>
  std::size_t remove_particles_if(Pred pred) {
    std::vector<std::uint32_t> keep;
    keep.reserve(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (!pred(std::as_const(p_), i)) keep.push_back(static_cast<std::uint32_t>(i));
      else if (!p_.is_fixed(i)) energy_guard_.reference -= particle_energy(i);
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
    for (std::uint64_t s = 0; s < steps; ++s) step_once(/*last=*/s + 1 == steps);
  }

  /// Advances until stop(*this) is true (checked every `check_every` steps) or max_steps
  /// were done. Returns true if the condition ended the run.
  template <class Pred>
  bool run_until(Pred stop, std::uint64_t max_steps, std::uint64_t check_every = 1) {
    setup();
    check_every = std::max<std::uint64_t>(1, check_every);
    for (std::uint64_t s = 0; s < max_steps; ++s) {
      const bool check = (s + 1) % check_every == 0;
      step_once(/*last=*/check || s + 1 == max_steps);
      if (check && stop(std::as_const(*this))) return true;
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
    Options o = opt_;
    if constexpr (requires { Stepper::k_stability_vs_verlet; })  // a stepper less stable than Verlet (Gear)
      o.max_dt_fraction_of_limit *= Stepper::k_stability_vs_verlet;
    engine::check_time_step<D>(
        p_, law_, walls_.size(), [&](std::size_t k) -> const Law& { return walls_.law(k); }, dt_, o, Stepper::name);
  }

  // ---------------------------------------------------------------- state

  /// The particles, read only: reading never changes what the next step computes.
  const ParticleSet<D>& particles() const { return p_; }
  /// Mutable access for bulk edits (velocities, spins). It marks the forces stale (the
  /// next run() re-evaluates them from the state as it is then), whether or not anything
  /// is changed: read through particles(), change single particles through set_velocity /
  /// set_spin. Do not add or remove particles here: use add_particle / remove_particles_if,
  /// which keep contact histories consistent.
  ParticleSet<D>& particles_mut() {
    forces_current_ = false;
    integration_.forget_movers();  // a fixed particle may be set moving, or moved
    edited_ = true;  // checked at the next run(), so a bad edit is blamed on the edit
    return p_;
  }
  const Law& law() const { return law_; }
  const Options& options() const { return opt_; }
  const std::vector<PlaneWall<D>>& walls() const { return walls_.walls(); }
  double dt() const { return dt_; }
  double time() const { return time_; }
  std::uint64_t step() const { return step_; }
  std::uint64_t rebuild_count() const { return rebuilds_; }
  const RemovedCount& removed() const { return removed_; }
  std::uint64_t next_id() const { return next_id_; }
  /// Contacts (overlapping pairs and wall contacts) at the last force evaluation.
  std::size_t contact_count() const { return contacts_; }
  std::size_t pair_list_size() const { return store_.pair_count(); }
  std::size_t mobile_count() const {
    std::size_t n = 0;
    for (auto im : p_.inv_mass) n += im != 0.0;
    return n;
  }

  double kinetic_energy() const { return p_.kinetic_energy(); }

  /// Particles asleep now (SleepOptions), and whether particle i is.
  std::size_t asleep_count() const { return sleep_.asleep_count(); }
  bool asleep(std::size_t i) const { return sleep_.asleep[i] != 0; }
  /// Contacts whose force was reused (not evaluated) at the last step.
  std::size_t frozen_contact_count() const { return sleep_.frozen_used; }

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
  network::ContactNetwork<D> network() const { return contacts_now().network(opt_.gravity); }

  /// Calls f(i, j, kinematics, force) for every contact now; j >= 0 a particle, j < 0 the
  /// plane -1-j. The force is that on i, evaluated from the stored history without
  /// advancing it.
  template <class F>
  void for_each_contact(F&& f) const {
    contacts_now().for_each(std::forward<F>(f));
  }

  // ---------------------------------------------------------------- checkpoints

  /// Writes the whole state (particles, contact histories, neighbour list, RNG, counters,
  /// step) so that load() + run gives the same bits as the uninterrupted run. `extra` is
  /// an opaque blob for the caller's own state (a deposition protocol's progress).
  void save_checkpoint(const std::string& path, const std::vector<unsigned char>& extra = {}) const {
    if constexpr (requires { Stepper::k_checkpointable; })
      require(Stepper::k_checkpointable, "save_checkpoint: the ", Stepper::name,
              " integrator keeps per-particle state the checkpoint does not store; use velocity Verlet");
    engine::Checkpoint::save(*this, path, extra);
  }

  /// Restores a simulation saved by save_checkpoint. The law type, stepper and dimension
  /// must match the file (the error says which does not); every field is checked before
  /// it is used. Observers are not saved: add them again. `extra` receives the caller's blob.
  static Simulation load_checkpoint(const std::string& path, std::vector<unsigned char>* extra = nullptr,
                                    Options options = {}) {
    return engine::Checkpoint::load<Simulation>(path, extra, std::move(options));
  }

  /// The simulation's random stream (deposition draws from it; it is checkpointed).
  Rng& rng() { return rng_; }

 private:
  friend struct engine::Checkpoint;
  using Coefficients = typename Law::Coefficients;

  struct ObserverEntry {
    std::uint64_t every;
    Observer f;
  };

  void check_index(std::size_t i, const char* what) const {
    require(i < p_.size(), what, ": particle index ", i, " is out of range (", p_.size(), " particles)");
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

  engine::ContactView<D, Law> contacts_now() const { return {p_, store_, walls_, law_, opt_.domain}; }
  double elastic_energy() const { return contacts_now().elastic_energy(); }
  void refresh_coefficients() {
    store_.refresh_coefficients([&](std::uint32_t i, std::uint32_t j) { return engine::pair_coefficients(law_, p_, i, j); });
  }

  // ---- the step
  void setup() {
    if (edited_) check_edited_state();
    if (!dt_checked_) {
      check_time_step();
      dt_checked_ = true;
    }
    if (need_rebuild_ || !store_.built) rebuild();
    else if (allowance_.size() != p_.size())  // a restored checkpoint
      allowance_.restore(p_, x_build_, opt_, dt_, cells_, walls_);
    if (integration_.movers_stale()) find_movers();  // after an edit or a restored checkpoint
    if (!forces_current_) compute_forces(false);
  }

  engine::RunClock clock() const { return {step_, time_, dt_}; }

  // After an edit through particles_mut(): every value still physical, or an error that
  // names the edit (not the time step) as the cause.
  void check_edited_state() {
    engine::check_edited_particles(p_, step_);
    edited_ = false;
    dt_checked_ = false;  // masses may have changed (positions are caught by the skin check)
  }

  // `last`: the caller looks at the state after this step (the end of a run, a stop check).
  void step_once(bool last) {
    // The drift, then, for each particle, the skin check, the reset of its force to its
    // weight for the coming evaluation, and the copy the force loop reads.
    auto* __restrict f = p_.f.data();
    auto* __restrict tq = p_.torque.data();
    const double* __restrict m = p_.mass.data();
    const double* __restrict im = p_.inv_mass.data();
    const Vec<D> g = opt_.gravity;
    bool past = need_rebuild_;
    bool rows_set = false;  // the reset went to the pair pass's rows (engine/drift_bookkeeping.hpp)
    if (need_rebuild_) {
      integration_.initial_all(p_, dt_, [&](std::size_t i) {
        f[i] = engine::weight<D>(m[i], im[i], g);
        tq[i] = DimTraits<D>::zero_spin();
      });
    } else {
      pair_loop_.where.resize(p_.size());
      pair_loop_.motion.resize(p_.size());
      engine::DriftBookkeeping<D> hook{p_.x.data(), x_build_.data(), allowance_.squared(), f, tq, m, im,
                                       p_.v.data(), p_.w.data(), p_.radius.data(), pair_loop_.where.data(),
                                       pair_loop_.motion.data(), g};
      hook.rows = pair_loop_.rows_for_drift(p_.size(), pass_switches(opt_.track_energy));
      // Still particles (fixed, at rest) keep their position and records; their force is
      // reset for the coming evaluation (what the base feels is read from it).
      integration_.initial(p_, dt_, hook, [&](std::size_t i) { hook.reset_still(i); });
      past = hook.past;
      rows_set = hook.rows != nullptr;
    }
    if (past) {  // (the rebuild also stops on a non-finite position, and packs the records)
      if (rows_set) pair_loop_.rows_to_forces(p_);  // the resets, to be reordered with the particles
      rows_set = false;
      rebuild();
    }
    compute_forces(true, /*weights_set=*/true, rows_set);
    const double gn = opt_.gravity.norm();
    auto evaluated = [&](auto&& visit) { pair_loop_.for_each_evaluated(store_, visit); };
    if (opt_.sleep.enabled) sleep_.hold(p_, opt_.sleep, gn, evaluated);
    // When nothing looks at the state before the next step, its drift pass gives this
    // step's final kick too (engine/integration.hpp).
    integration_.final(p_, dt_, /*defer=*/!last && !opt_.sleep.enabled && !watched_after(step_ + 1));
    if (opt_.sleep.enabled) sleep_.update(p_, opt_.sleep, dt_, gn, evaluated);
    ++step_;
    time_ += dt_;
    if (opt_.energy_check_every && step_ % opt_.energy_check_every == 0)
      energy_guard_.check(p_, energy(), opt_, clock());
    for (auto& o : observers_)
      if (step_ % o.every == 0) o.f(*this);
  }

  // Whether anything looks at the state after step n (an observer, the energy guard).
  bool watched_after(std::uint64_t n) const {
    if (opt_.energy_check_every && n % opt_.energy_check_every == 0) return true;
    for (const auto& o : observers_)
      if (n % o.every == 0) return true;
    return false;
  }

  [[noreturn]] void blow_up_nan(std::size_t i) const { engine::fail_non_finite(clock(), p_.id[i]); }

  // ---- neighbour rebuild with history transfer
  void rebuild() {
    // 1. periodic wrap; 2. removal of leavers through `remove` bounds; 3. from time to time
    // a spatial sort (engine/rebuild_order.hpp).
    for (std::size_t i = 0; i < p_.size(); ++i) {
      opt_.domain.wrap(p_.x[i]);
      if (!std::isfinite(p_.x[i].squaredNorm())) blow_up_nan(i);
    }
    const bool sort_now = opt_.sort_every_rebuilds > 0 && ++rebuilds_since_sort_ >= opt_.sort_every_rebuilds;
    if (sort_now) rebuilds_since_sort_ = 0;
    const auto keep = engine::rebuild_order(p_, opt_.domain, sort_now, opt_.skin, [&](std::size_t i) {
      ++removed_.total;
      removed_.mass += p_.mass[i];
      energy_guard_.reference -= particle_energy(i);
      removed_energy_ += leaver_energy(i);
    });
    if (keep) apply_reorder(*keep);  // also remaps the histories into the new indexing
    // 4. new pair list, histories carried over from the old one (same indexing now).
    neighbor::PairRows& fresh = spare_rows_;  // the list before last: its buffers are reused
    const neighbor::SearchInput<D> in{&p_.x, &p_.radius, &p_.inv_mass, opt_.skin, &opt_.domain};
    if (opt_.neighbor == NeighborMethod::cell_list) cells_.build(in, fresh, allowance_.request(opt_, p_, dt_));
    else kdtree_.build(in, fresh);
    store_.adopt(fresh, p_.size());
    refresh_coefficients();
    sleep_.forget_forces(store_.pair_count());
    walls_.find_candidates(p_, p_.x, opt_.skin);
    need_rebuild_ = false;
    ++rebuilds_;
    if (has_fresh_) {
      if (opt_.check_insertion_overlap) contacts_now().check_insertion(first_fresh_id_, opt_.insertion_overlap_tolerance);
      has_fresh_ = false;
    }
    x_build_ = p_.x;
    allowance_.set(p_, x_build_, opt_, dt_, cells_, walls_);  // how far each may move till the next
    find_movers();  // particles were added, removed or reordered
  }

  // The runs of movers (engine/integration.hpp), and every record packed: a still
  // particle's record is not rewritten until the runs are found again.
  void find_movers() {
    integration_.find_movers(p_);
    engine::pack_records(p_, pair_loop_.where, pair_loop_.motion);
  }

  // Reorders particles (keep[k] = old index of new particle k; a subset removes) and maps
  // the pair list and all histories to the new indices, mirroring a history when the
  // pair's order flips.
  void apply_reorder(const std::vector<std::uint32_t>& keep) {
    const std::size_t n_old = p_.size();
    std::vector<std::int64_t> new_of(n_old, -1);
    for (std::size_t k = 0; k < keep.size(); ++k) new_of[keep[k]] = static_cast<std::int64_t>(k);
    p_.reorder(keep);
    if constexpr (requires { integration_.stepper.reorder(keep); }) integration_.stepper.reorder(keep);  // per-particle stepper state (Gear)
    sleep_.reorder(keep);
    walls_.reorder(keep);
    if (!store_.built) return;
    store_.remap(new_of, keep.size());
    refresh_coefficients();
    sleep_.forget_forces(store_.pair_count());
    std::vector<Vec<D>> xb;
    xb.reserve(keep.size());
    for (std::size_t q = 0; q < keep.size(); ++q) xb.push_back(keep[q] < x_build_.size() ? x_build_[keep[q]] : p_.x[q]);
    x_build_.swap(xb);
  }

  // ---- forces
  // The pass's instantiation switches (ledger: the dissipation is booked at this pass).
  engine::PassSwitches pass_switches(bool ledger) const {
    return {opt_.domain.any_periodic(), ledger, opt_.sleep.enabled, opt_.batching == ContactBatching::scalar,
            p_.size() >= opt_.prefetch_from_particles};
  }

  // weights_set: every force and torque is the particle's reset (weight, 0) already;
  // rows_set: that reset is in the pair pass's rows instead (PairForceLoop::rows_for_drift).
  void compute_forces(bool update_history, bool weights_set = false, bool rows_set = false) {
    const std::size_t n = p_.size();
    if (!weights_set) {
      engine::pack_records(p_, pair_loop_.where, pair_loop_.motion);
      for (std::size_t i = 0; i < n; ++i) {
        p_.f[i] = engine::weight<D>(p_.mass[i], p_.inv_mass[i], opt_.gravity);
        p_.torque[i] = DimTraits<D>::zero_spin();
      }
    }
    const double dt = update_history ? dt_ : 0.0;
    overlap_ = {};
    const bool ledger = opt_.track_energy && update_history;
    const neighbor::ImageShifts<D> shifts(opt_.domain);
    engine::PairPass<D, Law> pass{p_, store_, sleep_, law_, shifts, dt, opt_.max_overlap_fraction, ledger_, overlap_,
                                  rows_set};
    contacts_ = pair_loop_.run(pass, pass_switches(ledger));
    contacts_ += ledger ? walls_.template forces<true>(p_, dt, opt_.max_overlap_fraction, ledger_, overlap_)
                        : walls_.template forces<false>(p_, dt, opt_.max_overlap_fraction, ledger_, overlap_);
    if (overlap_.worst > opt_.max_overlap_fraction) {
      const bool wall = overlap_.j >= p_.size();
      engine::fail_overlap(clock(), overlap_.worst, opt_.max_overlap_fraction, p_.id[overlap_.i], wall,
                           wall ? 0 : p_.id[overlap_.j]);
    }
    forces_current_ = true;
  }

  Law law_;
  Options opt_;
  engine::Integration<D, Stepper> integration_;  // the stepper over the particles that move
  double dt_ = 0;
  double time_ = 0;
  std::uint64_t step_ = 0;
  std::uint64_t next_id_ = 0;
  ParticleSet<D> p_;
  engine::ContactStore<D, Law> store_;       // pairs, histories, coefficients
  engine::WallContacts<D, Law> walls_;       // plane walls and their contacts
  engine::SleepTracker<D> sleep_;            // settled-work skipping (SleepOptions)
  engine::PairForceLoop<D, Law> pair_loop_;  // the pair-force pass and its scratch
  engine::EnergyGrowthGuard energy_guard_;
  engine::OverlapWatch overlap_;
  std::vector<Vec<D>> x_build_;  // positions at the last rebuild (the skin check)
  neighbor::PairRows spare_rows_;  // the previous pair list, refilled by the next rebuild
  engine::MoveAllowance<D> allowance_;  // per particle: how far it may move before a rebuild
  neighbor::CellList<D> cells_;
  neighbor::KdTreeSearch<D> kdtree_;
  bool need_rebuild_ = true;
  bool forces_current_ = false;
  bool dt_checked_ = false;
  bool edited_ = false;  // particles_mut() was called since the last run()
  bool has_fresh_ = false;  // particles added since the last rebuild (checked for overlaps there)
  std::uint64_t first_fresh_id_ = 0;
  std::uint32_t rebuilds_since_sort_ = 0;
  std::uint64_t rebuilds_ = 0;
  std::size_t contacts_ = 0;
  RemovedCount removed_;
  contact::DissipationLedger ledger_;
  double removed_energy_ = 0;  // J, mechanical energy of removed particles
  Rng rng_{0x5EED};
  std::vector<ObserverEntry> observers_;
};

}  // namespace grainline
