#pragma once
// What a simulation is told (SimulationOptions, SleepOptions, the neighbour method) and
// what it reports besides its state (EnergyReport, RemovedCount). Plain values: every
// engine part reads them, none of them depends on the engine.
#include <cstddef>
#include <cstdint>

#include "grainline/boundary/domain.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline {

enum class NeighborMethod : std::uint8_t { cell_list, kd_tree };

inline const char* to_string(NeighborMethod m) {
  return m == NeighborMethod::cell_list ? "cell-list" : "kd-tree";
}

/// How pair contacts are evaluated: in batches of the build's SIMD width (the default), or
/// one at a time in plain doubles. The kernel is branch-free, so both give the same bits
/// (tests/engine/test_lanes.cpp checks it); `scalar` exists for that check and to profile
/// the law without the batch gather. The energy ledger always runs one at a time.
enum class ContactBatching : std::uint8_t { simd, scalar };

/// Skipping settled work (off by default: in the paired study of docs/speed-accuracy.md,
/// section 4, it made a 600-grain pour 1.4-1.6x dearer and saved at most 9 % at rest,
/// with no pile observable changed beyond the noise of 14 pairs). A mobile particle that has been quiet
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

  ContactBatching batching = ContactBatching::simd;
  /// From this many particles on, the contact pass asks for each contact's data (the
  /// partner's records and forces, the pair's history) 32 contacts ahead, and the contact
  /// test for the partner's position 48 candidates ahead. Exact (the same bits either
  /// way); it pays only when that data no longer fits the cache. Settled 3D box on the
  /// 2-core VM, 2026-12-22: +46 % at 1 036 800 spheres, +19-33 % at 165 888 and 259 200,
  /// +6-12 % at 93 312, -2 % at 41 472 (docs/performance.md, "Prefetch").
  /// The SIMD pass only (not with sleep or the energy ledger). 0 = always, SIZE_MAX = never.
  std::size_t prefetch_from_particles = 64000;

  /// Grains in free flight (nothing within the skin) may move up to half their clearance
  /// (the gap to the nearest particle, wall or removal bound, at most one interaction
  /// range) before the list is rebuilt, instead of half the skin. Exact: no contact can be
  /// missed (an unlisted pair's two allowances add up to at most its gap); it only cuts the
  /// rebuilds that falling grains trigger. A grain fast enough to cross half the skin in
  /// under 800 steps is also listed with its neighbours up to 1600 |v| dt - skin beyond the
  /// skin (at most r_max + skin/2), so grains falling side by side keep flying: a 2 000-grain
  /// pour rebuilds 5.1x less often (docs/performance.md). Cell list in a domain with no periodic axis (the
  /// k-d tree and periodic domains keep the skin rule). Changes when the list is rebuilt, so
  /// the bits of a run (through the cell sort), not its physics.
  bool free_flight = true;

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


}  // namespace grainline
