#pragma once
// Internal to the engine: Simulation::save_checkpoint / load_checkpoint are the interface.
//
// A checkpoint holds the whole state of a simulation (particles, contact histories, the
// neighbour list, the RNG, counters, the step) so that load + run gives the bits of the
// uninterrupted run. The archive (io/binary.hpp) catches accidental damage (truncation,
// bit flips, versions) with its checksum; a file can still be crafted to pass it, so the
// loader reads it as untrusted input: every count is bounded, every index, enum and
// physical value is checked before it is used, and the error names the field.
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <unordered_set>
#include <vector>

#include "grainline/contact/contact_params.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/engine/options.hpp"
#include "grainline/io/binary.hpp"

namespace grainline::engine {

struct Checkpoint {
  static constexpr const char* k_magic = "GRAINLINE-CHECKPOINT";
  static constexpr std::uint32_t k_format_version = 4;  // 3: energy carried out by removed particles; 4: extra reach of fast grains

  template <class Sim>
  static void save(const Sim& s, const std::string& path, const std::vector<unsigned char>& extra) {
    io::BinaryWriter w;
    Put put{w};
    w.put(std::string(Sim::law_type::name()));
    w.put(std::string(Sim::stepper_type::name));
    w.put<std::int32_t>(Sim::dim);
    put_params(w, s.law_.params());
    put(s.dt_);
    option_fields(put, s.opt_);
    counter_fields(put, s);
    for (auto x : s.rng_.state()) put(x);
    s.walls_.save_walls(w, &put_params);
    s.p_.for_each_array([&](const char*, const auto& a) { put(a); });
    list_fields(put, s);
    s.sleep_.save(w);
    s.store_.save(w);
    s.walls_.save_histories(w);
    put(std::uint64_t{extra.size()});
    w.raw(extra.data(), extra.size());
    w.save(path, k_magic, k_format_version);
  }

  template <class Sim>
  static Sim load(const std::string& path, std::vector<unsigned char>* extra, typename Sim::Options options) {
    constexpr int D = Sim::dim;
    using Law = typename Sim::law_type;
    auto r = io::BinaryReader::load(path, k_magic, k_format_version);
    Get get{r, path};
    const auto law_name = r.get_string();
    const auto stepper_name = r.get_string();
    const auto dim = r.get<std::int32_t>();
    require(law_name == Law::name(), "checkpoint '", path, "' was written with contact law '", law_name,
            "', this program uses '", Law::name(), "'");
    require(stepper_name == Sim::stepper_type::name, "checkpoint '", path, "' was written with integrator '",
            stepper_name, "', this program uses '", Sim::stepper_type::name, "'");
    require(dim == D, "checkpoint '", path, "' holds a ", dim, "D simulation, this program is ", D, "D");
    const auto params = get_params(r);
    double dt = 0;
    get(dt);
    option_fields(get, options);
    // The constructors check the law, dt and every option as for a new simulation.
    Sim s(Law(params), dt, options);
    counter_fields(get, s);
    require(std::isfinite(s.time_) && std::isfinite(s.removed_.mass) && std::isfinite(s.energy_guard_.reference) &&
                std::isfinite(s.ledger_.normal_dashpot) && std::isfinite(s.ledger_.tangential) &&
                std::isfinite(s.removed_energy_),
            "checkpoint '", path, "' is inconsistent: a counter (time, removed mass, energies) is not finite");
    Rng::State rs;
    for (auto& x : rs) get(x);
    s.rng_.set_state(rs);
    s.walls_.load_walls(r, &get_params, path);
    s.p_.for_each_array([&](const char*, auto& a) { get(a); });
    const std::size_t n = s.p_.size();
    check_particles<D>(s.p_, s.next_id_, path);
    bool built = false;
    list_fields(get, s, &built);
    require(!s.opt_.sleep.enabled || (s.opt_.sleep.speed > 0 && s.opt_.sleep.quiet_time >= 0 &&
                                      s.opt_.sleep.wake_force > 0 && std::isfinite(s.opt_.sleep.quiet_time)),
            "checkpoint '", path, "' is inconsistent: invalid sleep options");
    s.sleep_.load(r, n, path);
    s.store_.load(r, n, built, path);
    s.walls_.load_histories(r, n, path);
    std::uint64_t nextra = 0;
    get(nextra);
    // The block is the rest of the file: its size is checked before anything is allocated
    // (a crafted size below any fixed cap could still ask for a gigabyte).
    require(nextra == r.remaining(), "checkpoint '", path, "' is inconsistent: extra block of ", nextra,
            " bytes where ", r.remaining(), " remain");
    std::vector<unsigned char> blob(static_cast<std::size_t>(nextra));
    if (!blob.empty()) r.raw(blob.data(), blob.size());
    require(r.at_end(), "checkpoint '", path, "' has unread data at the end");
    if (built) {
      // Particles added since the last rebuild (saved between an insertion and the next
      // step) have no pair row and no rebuild position yet; the rebuild that lists them is
      // then still to come, and the wall candidates are found there (nothing reads them
      // before it). Otherwise every particle has its row and the candidates are those of
      // the rebuild positions, as the uninterrupted run has them.
      const std::size_t rows = s.store_.listed_rows(n);
      require(s.x_build_.size() == rows, "checkpoint '", path, "' is inconsistent: ", s.x_build_.size(),
              " rebuild positions for ", rows, " neighbour list rows");
      require(rows == n || s.need_rebuild_, "checkpoint '", path, "' is inconsistent: ", n - rows,
              " particles have no neighbour list row and no rebuild is pending");
      for (const auto& x : s.x_build_)
        require(all_finite<D>(x), "checkpoint '", path, "' is inconsistent: a rebuild position is not finite");
      // The list was made with these reaches; one beyond what the search holds would let
      // a listed-looking pair go unlisted (engine/move_allowance.hpp).
      const auto& extra_reach = s.allowance_.extra_reach();
      require(extra_reach.empty() || extra_reach.size() == rows, "checkpoint '", path, "' is inconsistent: ",
              extra_reach.size(), " extra reaches for ", rows, " neighbour list rows");
      const double cap = n ? decltype(s.allowance_)::extra_cap(s.opt_, s.p_) : 0.0;
      for (const double e : extra_reach)
        require(e >= 0 && e <= cap, "checkpoint '", path, "' is inconsistent: an extra reach of ", e,
                " m is outside [0, r_max + skin/2]");
      s.refresh_coefficients();
      if (rows == n) s.walls_.find_candidates(s.p_, s.x_build_, s.opt_.skin);
    }
    if (extra) *extra = std::move(blob);
    return s;
  }

 private:
  // The fields, each list written once and run both ways: Put writes every field, Get
  // reads it back (checking flags and enum codes as it goes).
  template <class Io, class O>
  static void option_fields(Io& io, O& o) {
    io(o.gravity), io(o.skin), io(o.neighbor), io(o.domain.lo), io(o.domain.hi);
    for (auto& b : o.domain.bound) io(b);
    io(o.density), io(o.shape2d), io(o.sort_every_rebuilds), io(o.track_energy);
  }
  template <class Io, class S>
  static void counter_fields(Io& io, S& s) {
    io(s.step_), io(s.time_), io(s.next_id_), io(s.rebuilds_), io(s.removed_.total), io(s.removed_.mass),
        io(s.energy_guard_.reference), io(s.energy_guard_.checked), io(s.ledger_.normal_dashpot),
        io(s.ledger_.tangential), io(s.removed_energy_), io(s.has_fresh_), io(s.first_fresh_id_);
  }
  // The neighbour list's bookkeeping and the sleep options. `built` receives the store's
  // flag on load (the store sets it itself once its list is checked).
  template <class Io, class S>
  static void list_fields(Io& io, S& s, bool* built = nullptr) {
    if constexpr (std::is_const_v<S>) io(s.store_.built);
    else io(*built);
    io(s.need_rebuild_), io(s.forces_current_), io(s.rebuilds_since_sort_), io(s.x_build_), io(s.allowance_.extra_reach());
    io(s.opt_.sleep.enabled), io(s.opt_.sleep.speed), io(s.opt_.sleep.quiet_time), io(s.opt_.sleep.wake_force);
  }

  // Largest valid code of each enum a checkpoint holds.
  static constexpr int largest(NeighborMethod) { return 1; }
  static constexpr int largest(Bound) { return 2; }
  static constexpr int largest(Shape2D) { return 1; }
  static constexpr int largest(Role) { return 2; }

  struct Put {
    io::BinaryWriter& w;
    template <class T>
    void operator()(const T& v) const {
      if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) w.put(v);
      else w.put<T::RowsAtCompileTime>(v);
    }
    template <class T, class A>
    void operator()(const std::vector<T, A>& a) const {
      w.put_vector(a, [this](io::BinaryWriter&, const T& e) { (*this)(e); });
    }
  };
  struct Get {
    io::BinaryReader& r;
    const std::string& path;
    template <class T>
    void operator()(T& v) const {
      if constexpr (std::is_same_v<T, bool>) {
        const auto b = r.get<std::uint8_t>();
        require(b <= 1, "checkpoint '", path, "' is inconsistent: a flag is ", int(b), ", neither 0 nor 1");
        v = b != 0;
      } else if constexpr (std::is_enum_v<T>) {
        v = r.get<T>();
        require(static_cast<int>(v) >= 0 && static_cast<int>(v) <= largest(T{}), "checkpoint '", path,
                "' is inconsistent: invalid code ", static_cast<int>(v), " of a setting");
      } else if constexpr (std::is_arithmetic_v<T>) {
        v = r.get<T>();
      } else {
        v = r.get_vec<T::RowsAtCompileTime>();
      }
    }
    template <class T, class A>
    void operator()(std::vector<T, A>& a) const {
      constexpr std::size_t bytes = std::is_same_v<T, bool> || std::is_enum_v<T> || std::is_arithmetic_v<T>
                                        ? sizeof(T)
                                        : sizeof(double);
      auto v = r.get_vector<T>(
          [this](io::BinaryReader&) {
            if constexpr (std::is_enum_v<T>) return r.get<T>();  // roles: checked with the particles
            else {
              T e;
              (*this)(e);
              return e;
            }
          },
          bytes);
      a.assign(v.begin(), v.end());
    }
  };

 public:
  static void put_params(io::BinaryWriter& w, const contact::ContactParams& p) {
    w.put(p.kn);
    w.put(p.kt);
    w.put(p.gamma_n);
    w.put(p.gamma_t);
    w.put(p.mu);
    w.put(p.restitution);
    w.put(p.gamma_t_ratio);
  }
  static contact::ContactParams get_params(io::BinaryReader& r) {
    contact::ContactParams p;
    p.kn = r.get<double>();
    p.kt = r.get<double>();
    p.gamma_n = r.get<double>();
    p.gamma_t = r.get<double>();
    p.mu = r.get<double>();
    p.restitution = r.get<double>();
    p.gamma_t_ratio = r.get<double>();
    return p;
  }

 private:
  /// Every particle array of one length, every value physical: finite state, positive
  /// radius and mass, inverse mass and inertia that agree with the role (0 for a fixed
  /// particle), a known role, ids unique and below the next id.
  template <int D, class P>
  static void check_particles(const P& p, std::uint64_t next_id, const std::string& path) {
    const std::size_t n = p.x.size();
    p.for_each_array([&](const char* name, const auto& a) {
      require(a.size() == n, "checkpoint '", path, "' is inconsistent: particle array '", name, "' has ",
              a.size(), " entries for ", n, " particles");
    });
    std::unordered_set<std::uint64_t> ids;
    ids.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto bad = [&](const char* what) {
        fail("checkpoint '", path, "' is inconsistent: particle ", i, " has ", what);
      };
      if (!valid_role(p.role[i])) bad("an invalid role");
      if (!(std::isfinite(p.radius[i]) && p.radius[i] > 0)) bad("a radius that is not finite and > 0");
      if (!(std::isfinite(p.mass[i]) && p.mass[i] > 0)) bad("a mass that is not finite and > 0");
      const bool fixed = is_boundary(p.role[i]);
      if (fixed ? p.inv_mass[i] != 0.0 : !(p.inv_mass[i] > 0 && std::isfinite(p.inv_mass[i])))
        bad("an inverse mass that does not match its role");
      if (fixed ? p.inv_inertia[i] != 0.0 : !(p.inv_inertia[i] > 0 && std::isfinite(p.inv_inertia[i])))
        bad("an inverse moment of inertia that does not match its role");
      if (!(all_finite<D>(p.x[i]) && all_finite<D>(p.v[i]) && all_finite<D>(p.f[i]) &&
            std::isfinite(DimTraits<D>::spin_norm2(p.w[i])) && std::isfinite(DimTraits<D>::spin_norm2(p.torque[i])) &&
            std::isfinite(p.insert_time[i])))
        bad("a non-finite position, velocity, spin, force or insertion time");
      if (p.id[i] >= next_id || !ids.insert(p.id[i]).second) bad("an id that is repeated or not below the next id");
    }
  }
};

}  // namespace grainline::engine
