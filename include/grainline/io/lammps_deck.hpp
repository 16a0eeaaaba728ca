#pragma once
// A grainline scene as a LAMMPS input deck, for runs that outgrow one machine
// (`mpirun -np N lmp -in in.NAME`), and read back with io/lammps_dump.hpp.
//
// What is carried over, and how (the mapping of benchmarks/lammps/*, which runs LAMMPS on
// the same scenes side by side):
//   particles      NAME.data, atom_style sphere: id = grainline id + 1, diameter, density
//                  rho = m / (4/3 pi r^3) (LAMMPS's mass of a sphere, also in 2D: the
//                  paper's convention), position, velocity and spin.
//                  Types: 1 mobile bulk, 2 fixed base, 3 fixed wall particles.
//   law            pair gran/hooke/history or gran/hertz/history with k_n k_t gamma_n
//                  gamma_t mu dampflag = ContactParams (same conventions: gamma per unit
//                  effective mass; Hertz scales every force by sqrt(delta R_eff));
//                  dampflag 0 when gamma_t = 0.
//   fixed          `fix freeze` (m_eff = m of the mobile partner, as in grainline),
//                  out of the integrator and of gravity; pairs among them excluded.
//   walls          axis-aligned PlaneWalls as `fix wall/gran` with their own parameters.
//   domain         periodic -> p, remove -> f (lost atoms ignored: grainline removes
//                  them), open -> m (shrink-wrapped, at least the scene's extent);
//                  2D: the xy plane, z periodic and one diameter thick, `fix enforce2d`
//                  last.
//   integrator     fix nve/sphere (velocity Verlet, as integrate::VelocityVerlet); 2D discs
//                  (Shape2D::disc) with its `disc` keyword.
//   gravity, dt, skin (neighbor SKIN bin, every step checked).
//   pouring        optionally a LammpsPour: `fix pour` into a block region, run for its
//                  steps, then unfixed before the settling run.
//   output         atom dump `id type x y z radius mass vx vy vz` and the local dump of
//                  this library's recipe (LammpsLocalColumns{}), both %.17g, every
//                  dump_every steps: LammpsDeck::read_options() reads them straight back.
// What cannot be carried is refused with the reason (restitution-based damping,
// oblique walls, another integrator, fixed particles outside a bounded box) or listed in
// LammpsDeck::notes (tangential histories start at zero; sleeping has no counterpart).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/io/lammps_dump.hpp"
#include "grainline/simulation.hpp"

namespace grainline::io {

/// LAMMPS `fix pour`: `count` spheres of uniform diameters in [d_min, d_max] inserted into
/// the block [lo, hi] at the given volume fraction per batch, with an initial velocity,
/// for `steps` steps (LAMMPS inserts fewer per batch than asked in a narrow region: a
/// fixed number of steps, not a count, ends the pour; /work/shared/lammps/README.md).
template <int D>
struct LammpsPour {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Zero();  // m
  std::uint64_t count = 0;
  double d_min = 0.8 * k_paper_diameter, d_max = 1.2 * k_paper_diameter;  // m
  double density = k_paper_density;                                       // kg/m^3
  double volume_fraction = 0.3;
  Vec<D> velocity = Vec<D>::Zero();  // m/s; LAMMPS: vy <= 0 in 2D, vz <= 0 in 3D
  std::uint64_t seed = 4767548;      // LAMMPS's random seed, > 0
  std::uint64_t steps = 0;           // steps with the pour active
};

struct LammpsDeckOptions {
  std::string name = "scene";       // in.NAME, NAME.data, NAME_atoms.dump, NAME_pairs.dump
  std::uint64_t steps = 1000;       // steps run (after the pour, if any)
  std::uint64_t dump_every = 0;     // 0: dump the first and the last step only
  std::uint64_t thermo_every = 1000;
};

/// What write_lammps_deck wrote, and how to read its results back.
struct LammpsDeck {
  std::string directory;            // run LAMMPS here: `cd DIR && lmp -in in.NAME`
  std::string input, data;          // files written
  std::string atom_dump, pair_dump;  // files the run will write
  std::uint64_t total_steps = 0;
  std::map<int, Role> type_roles;   // the deck's atom types that are not bulk
  std::vector<std::string> notes;   // what the deck does not carry (also in the input)

  /// Options that read the deck's dumps: its types' roles, its local columns.
  LammpsReadOptions read_options() const {
    LammpsReadOptions o;
    o.type_roles = type_roles;
    o.local = LammpsLocalColumns{};
    return o;
  }
  /// `cd DIR && LMP -in in.NAME -log log.NAME -screen none` (LMP: e.g. "mpirun -np 64 lmp").
  std::string command(const std::string& lmp = "lmp") const {
    return "cd '" + directory + "' && " + lmp + " -in " +
           std::filesystem::path(input).filename().string() + " -log log." +
           std::filesystem::path(input).filename().string().substr(3) + " -screen none";
  }
};

namespace detail {

inline std::string g17(double x) {
  if (x == 0) return "0";  // also -0, which LAMMPS reads fine but people misread
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

/// LAMMPS gran/*/history arguments of a ContactParams: kn kt gamma_n gamma_t xmu dampflag.
inline std::string gran_args(const contact::ContactParams& p, const char* what) {
  require(p.restitution == 0, what, ": restitution-based damping (ContactParams::restitution = ",
          p.restitution, ") gives each pair its own gamma_n; LAMMPS's gran styles take one "
          "gamma_n: give gamma_n instead to export the scene");
  return g17(p.kn) + " " + g17(p.kt) + " " + g17(p.gamma_n) + " " + g17(p.gamma_t) + " " +
         g17(p.mu) + " " + (p.gamma_t > 0 ? "1" : "0");
}

template <class Law>
const char* gran_style() {
  if constexpr (std::is_same_v<typename Law::spring_type, contact::LinearSpring>) return "hooke/history";
  else if constexpr (std::is_same_v<typename Law::spring_type, contact::HertzSpring>) return "hertz/history";
  else static_assert(sizeof(Law) == 0, "write_lammps_deck: no LAMMPS pair style for this law");
}

inline int lammps_type(Role r) { return r == Role::bulk ? 1 : r == Role::base ? 2 : 3; }

}  // namespace detail

/// Writes DIR/in.NAME and DIR/NAME.data: the scene `sim` as it is now (see the file
/// comment), run for opt.steps steps (after the pour's, if any).
template <int D, class Law, class Stepper>
LammpsDeck write_lammps_deck(const Simulation<D, Law, Stepper>& sim, const std::string& dir,
                             const LammpsDeckOptions& opt = {},
                             const std::type_identity_t<std::optional<LammpsPour<D>>>& pour =
                                 std::nullopt) {
  static_assert(D == 2 || D == 3, "write_lammps_deck: D must be 2 or 3");
  using detail::g17;
  require(std::string_view(Stepper::name) == integrate::VelocityVerlet::name,
          "write_lammps_deck: LAMMPS integrates with velocity Verlet (fix nve/sphere); this "
          "scene uses ", Stepper::name, ": export a Simulation with integrate::VelocityVerlet");
  require(!opt.name.empty() && opt.name.find_first_of("/ \t'\"") == std::string::npos,
          "write_lammps_deck: name '", opt.name, "' must be a plain file stem");
  require(opt.steps > 0 || (pour && pour->steps > 0), "write_lammps_deck: nothing to run "
          "(steps = 0 and no pour)");
  const auto& p = sim.particles();
  const auto& so = sim.options();
  const std::size_t n = p.size();
  require(n > 0 || pour, "write_lammps_deck: the scene has no particles and no pour");

  LammpsDeck deck;
  deck.directory = dir;
  deck.input = dir + "/in." + opt.name;
  deck.data = dir + "/" + opt.name + ".data";
  deck.atom_dump = dir + "/" + opt.name + "_atoms.dump";
  deck.pair_dump = dir + "/" + opt.name + "_pairs.dump";
  deck.total_steps = opt.steps + (pour ? pour->steps : 0);
  const std::uint64_t every = opt.dump_every ? opt.dump_every : deck.total_steps;

  // ---- types and extents
  std::array<bool, 4> has_type{};
  double r_max = 0;
  Vec<D> ext_lo = Vec<D>::Constant(std::numeric_limits<double>::infinity());
  Vec<D> ext_hi = -ext_lo;
  for (std::size_t i = 0; i < n; ++i) {
    const int t = detail::lammps_type(p.role[i]);
    require(p.is_fixed(i) == (t != 1), "write_lammps_deck: particle ", p.id[i], " (role ",
            to_string(p.role[i]), ") is ", p.is_fixed(i) ? "fixed" : "mobile",
            ": LAMMPS types hold mobile bulk and fixed base / wall particles only");
    has_type[t] = true;
    r_max = std::max(r_max, p.radius[i]);
    for (int k = 0; k < D; ++k) {
      ext_lo[k] = std::min(ext_lo[k], p.x[i][k] - p.radius[i]);
      ext_hi[k] = std::max(ext_hi[k], p.x[i][k] + p.radius[i]);
    }
  }
  if (pour) {
    require(pour->count > 0 && pour->steps > 0, "write_lammps_deck: a pour needs count > 0 and "
            "steps > 0");
    require(pour->d_min > 0 && pour->d_max >= pour->d_min, "write_lammps_deck: pour diameters "
            "need 0 < d_min <= d_max");
    require(pour->density > 0 && pour->volume_fraction > 0 && pour->volume_fraction < 1 &&
                pour->seed > 0, "write_lammps_deck: pour density > 0, 0 < volume_fraction < 1, "
            "seed > 0");
    const Vec<D> g_dir = so.gravity.normalized();
    require((g_dir + up<D>()).norm() < 1e-12, "write_lammps_deck: fix pour needs gravity along ",
            D == 2 ? "-y" : "-z", " (LAMMPS's rule)");
    require(pour->velocity[D - 1] <= 0, "write_lammps_deck: fix pour inserts with a downward "
            "velocity (", D == 2 ? "vy" : "vz", " <= 0)");
    has_type[1] = true;
    r_max = std::max(r_max, 0.5 * pour->d_max);
    for (int k = 0; k < D; ++k) {
      require(pour->hi[k] > pour->lo[k], "write_lammps_deck: the pour region needs lo < hi");
      ext_lo[k] = std::min(ext_lo[k], pour->lo[k]);
      ext_hi[k] = std::max(ext_hi[k], pour->hi[k]);
    }
  }
  // ---- walls (fix wall/gran planes are axis-aligned)
  struct WallOut {
    int axis;
    bool lower;  // particles on the + side
    double at;
  };
  std::vector<WallOut> walls;
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const auto& wall = sim.walls()[w];
    int axis = -1;
    for (int k = 0; k < D; ++k)
      if (std::abs(std::abs(wall.normal[k]) - 1.0) < 1e-12) axis = k;
    require(axis >= 0, "write_lammps_deck: wall ", w, " has normal (", wall.normal.transpose(),
            "): fix wall/gran planes are perpendicular to x, y or z");
    walls.push_back({axis, wall.normal[axis] > 0, wall.point[axis]});
    ext_lo[axis] = std::min(ext_lo[axis], wall.point[axis]);
    ext_hi[axis] = std::max(ext_hi[axis], wall.point[axis]);
  }
  // ---- box
  std::array<double, 3> lo{}, hi{};
  std::array<std::string, 3> bnd;
  const double margin = 2 * r_max;
  for (int k = 0; k < D; ++k) {
    const Bound b = so.domain.bound[k];
    if (b == Bound::open) {
      require(std::isfinite(ext_lo[k]), "write_lammps_deck: open axis ", k, " has no extent "
              "(no particle, wall or pour region)");
      lo[k] = ext_lo[k] - margin;
      hi[k] = ext_hi[k] + margin;
      bnd[k] = "m";
    } else {
      lo[k] = so.domain.lo[k];
      hi[k] = so.domain.hi[k];
      bnd[k] = b == Bound::periodic ? "p" : "f";
    }
  }
  if constexpr (D == 2) {
    lo[2] = -r_max;
    hi[2] = r_max;
    bnd[2] = "p";
  }
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k)
      require(bnd[k] != "f" || (p.x[i][k] >= lo[k] && p.x[i][k] < hi[k]), "write_lammps_deck: ",
              p.is_fixed(i) ? "fixed " : "", "particle ", p.id[i], " lies outside the domain on "
              "axis ", k, " (", p.x[i][k], " not in [", lo[k], ", ", hi[k], ")): LAMMPS would "
              "lose it at read_data");

  if (so.sleep.enabled)
    deck.notes.push_back("grainline's sleeping (options.sleep) has no LAMMPS counterpart: "
                         "every particle is integrated");
  if (sim.contact_count() > 0)
    deck.notes.push_back("tangential contact histories are not carried: they start at zero");
  if (has_type[2]) deck.type_roles[2] = Role::base;
  if (has_type[3]) deck.type_roles[3] = Role::wall;

  std::filesystem::create_directories(dir);
  // ---- data file
  {
    std::ofstream f(deck.data);
    require(static_cast<bool>(f), "write_lammps_deck: cannot write '", deck.data, "'");
    f.precision(17);
    f << "grainline scene (" << D << "D, " << n << " particles), io::write_lammps_deck\n\n"
      << n << " atoms\n3 atom types\n\n";
    static constexpr const char* ax = "xyz";
    for (int k = 0; k < 3; ++k) f << lo[k] << " " << hi[k] << " " << ax[k] << "lo " << ax[k] << "hi\n";
    f << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < n; ++i) {
      const double r = p.radius[i];
      f << p.id[i] + 1 << " " << detail::lammps_type(p.role[i]) << " " << 2 * r << " "
        << p.mass[i] / sphere_mass(r, 1.0) << " " << p.x[i][0] << " " << p.x[i][1] << " "
        << (D == 3 ? p.x[i][D - 1] : 0.0) << "\n";
    }
    f << "\nVelocities\n\n";
    for (std::size_t i = 0; i < n; ++i) {
      f << p.id[i] + 1 << " " << p.v[i][0] << " " << p.v[i][1] << " "
        << (D == 3 ? p.v[i][D - 1] : 0.0) << " ";
      if constexpr (D == 2) f << "0 0 " << p.w[i] << "\n";
      else f << p.w[i][0] << " " << p.w[i][1] << " " << p.w[i][2] << "\n";
    }
    require(static_cast<bool>(f), "write_lammps_deck: error writing '", deck.data, "'");
  }
  // ---- input
  std::ofstream f(deck.input);
  require(static_cast<bool>(f), "write_lammps_deck: cannot write '", deck.input, "'");
  const auto& law = sim.law().params();
  const std::string style = detail::gran_style<Law>();
  f << "# grainline scene as a LAMMPS input (io::write_lammps_deck): " << n << " particles, "
    << Law::name() << ", dt " << g17(sim.dt()) << " s\n"
    << "# Run: lmp -in in." << opt.name << "   (a cluster: mpirun -np N lmp -in in." << opt.name
    << ")\n# Read back: io::LammpsDump<" << D << ">(\"" << opt.name << "_atoms.dump\", \""
    << opt.name << "_pairs.dump\", deck.read_options())\n"
    << "# Types: 1 mobile bulk, 2 fixed base, 3 fixed wall (read options: type_roles = "
       "{{2, Role::base}, {3, Role::wall}} for the types present, default local columns)\n";
  for (const auto& note : deck.notes) f << "# Note: " << note << "\n";
  f << "\nunits        si\ndimension    " << D << "\natom_style   sphere\nboundary     "
    << bnd[0] << " " << bnd[1] << " " << bnd[2] << "\nnewton       off\n"
    << "comm_modify  vel yes\nread_data    " << opt.name << ".data\n";
  f << "group        flow type 1\n";
  if (has_type[2] || has_type[3]) f << "group        fixed type 2 3\n";
  f << "pair_style   gran/" << style << " " << detail::gran_args(law, "the contact law")
    << "\npair_coeff   * *\n"
    << "neighbor     " << g17(so.skin) << " bin\n"
    << "neigh_modify delay 0 every 1 check yes";
  for (int a = 2; a <= 3; ++a)
    for (int b = a; b <= 3; ++b)
      if (has_type[a] && has_type[b]) f << " exclude type " << a << " " << b;
  f << "\ntimestep     " << g17(sim.dt()) << "\n";
  if (has_type[2] || has_type[3]) f << "fix          frz fixed freeze\n";
  f << "fix          integ flow nve/sphere"
    << (D == 2 && so.shape2d == Shape2D::disc ? " disc" : "") << "\n";
  const double g = so.gravity.norm();
  if (g > 0) {
    const Vec<D> u = so.gravity / g;
    f << "fix          grav flow gravity " << g17(g) << " vector " << g17(u[0]) << " " << g17(u[1])
      << " " << (D == 3 ? g17(u[D - 1]) : "0") << "\n";
  }
  static constexpr const char* plane[] = {"xplane", "yplane", "zplane"};
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const auto& wall = sim.walls()[w];
    const std::string at = g17(walls[w].at);
    f << "fix          wall" << w << " flow wall/gran " << style << " "
      << detail::gran_args(wall.params, "a wall") << " " << plane[walls[w].axis] << " "
      << (walls[w].lower ? at + " NULL" : "NULL " + at) << "   # " << to_string(wall.role)
      << "\n";
  }
  if (pour) {
    const auto& q = *pour;
    f << "region       src block " << g17(q.lo[0]) << " " << g17(q.hi[0]) << " " << g17(q.lo[1])
      << " " << g17(q.hi[1]) << " "
      << (D == 3 ? g17(q.lo[D - 1]) + " " + g17(q.hi[D - 1]) : g17(lo[2]) + " " + g17(hi[2]))
      << " units box\n"
      << "fix          ins flow pour " << q.count << " 1 " << q.seed << " vol "
      << g17(q.volume_fraction) << " 100 diam range " << g17(q.d_min) << " " << g17(q.d_max)
      << " dens " << g17(q.density) << " " << g17(q.density) << " vel ";
    if constexpr (D == 2) f << g17(q.velocity[0]) << " " << g17(q.velocity[0]) << " " << g17(q.velocity[1]);
    else
      f << g17(q.velocity[0]) << " " << g17(q.velocity[0]) << " " << g17(q.velocity[1]) << " "
        << g17(q.velocity[1]) << " " << g17(q.velocity[2]);
    f << " region src\n";
  }
  if constexpr (D == 2) f << "fix          e2d all enforce2d   # must be the last fix\n";
  f << "compute      pid all property/local patom1 patom2\n"
    << "compute      pfc all pair/local dist force fx fy fz p1 p2 p3\n"
    << "dump         atoms all custom " << every << " " << opt.name
    << "_atoms.dump id type x y z radius mass vx vy vz\n"
    << "dump_modify  atoms format float %.17g sort id\n"
    << "dump         pairs all local " << every << " " << opt.name
    << "_pairs.dump c_pid[1] c_pid[2] c_pfc[1] c_pfc[2] c_pfc[3] c_pfc[4] c_pfc[5] c_pfc[6] "
       "c_pfc[7] c_pfc[8]\n"
    << "dump_modify  pairs format float %.17g\n"
    << "compute      kin all ke\n"
    << "thermo_style custom step time atoms c_kin\n"
    << "thermo_modify lost ignore norm no\n"
    << "thermo       " << std::max<std::uint64_t>(1, opt.thermo_every) << "\n";
  if (pour) f << "run          " << pour->steps << "\nunfix        ins\n";
  if (opt.steps > 0) f << "run          " << opt.steps << "\n";
  require(static_cast<bool>(f), "write_lammps_deck: error writing '", deck.input, "'");
  return deck;
}

}  // namespace grainline::io
