#pragma once
// The four fields an ensemble of packings accumulates (paper Figs 2-3 and Supp. Figs
// 11-12): contact lines (R), force lines (F_n-weighted R), random-walk lines (R weighted by
// F_c^RW) and the layering order, all binned the same way, one realization per packing.
// PileEnsemble and SiloEnsemble differ only in their coordinates and profiles.
#include <cstddef>
#include <cstdint>
#include <span>

#include "grainline/network/contact_network.hpp"
#include "grainline/analysis/displacement.hpp"
#include "grainline/analysis/field.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/analysis/random_walk.hpp"

namespace grainline::analysis {

template <class Coords>
struct NetworkFields {
  VectorField<Coords> contact, force, rw;
  ScalarField<Coords> layering;

  NetworkFields(const Grid<Coords::dim>& grid, const Coords& coords)
      : contact(grid, coords), force(grid, coords), rw(grid, coords), layering(grid, coords) {}

  /// Bins one packing (each field closes its realization). `walk` is its random walk (its
  /// contact loads weight the RW lines). Returns the contact vectors R, which callers reuse.
  template <int D>
  ParticleVectors<D> add(const ContactNetwork<D>& net, const RandomWalkResult& walk) {
    static_assert(Coords::space_dim == D, "NetworkFields: coordinates of another dimension");
    auto R = contact_vectors(net);
    const auto Rf = force_vectors(net);
    const auto Rw = weighted_contact_vectors(net, std::span<const double>(walk.contact_load));
    bin_vectors(contact, net, std::span<const Vec<D>>(R.r));
    bin_vectors(force, net, std::span<const Vec<D>>(Rf.r));
    bin_vectors(rw, net, std::span<const Vec<D>>(Rw.r));
    const auto layer = layering_order(net);
    bin_scalars(layering, net, std::span<const double>(layer));
    return R;
  }

  void merge(const NetworkFields& o) {
    contact.merge(o.contact);
    force.merge(o.force);
    rw.merge(o.rw);
    layering.merge(o.layering);
  }

  template <class Ar>
  void archive(Ar& ar) {
    ar.nested("contact", contact);
    ar.nested("force", force);
    ar.nested("rw", rw);
    ar.nested("layering", layering);
  }
};

/// What PileEnsemble and SiloEnsemble hold alike: the four fields, the random walk's
/// stranded weight and the realization count, with their accessors. Each adds its own
/// profiles and archives these members under its own record names.
template <class Coords>
class NetworkFieldEnsemble {
 public:
  using VField = VectorField<Coords>;
  using SField = ScalarField<Coords>;

  std::size_t realizations() const { return realizations_; }
  const VField& contact_field() const { return fields_.contact; }
  const VField& force_field() const { return fields_.force; }
  const VField& rw_field() const { return fields_.rw; }
  const SField& layering_field() const { return fields_.layering; }
  /// Mean fraction of the weight stranded on rattlers and dead ends (RW).
  double stranded_fraction() const { return realizations_ ? stranded_ / realizations_ : 0; }

 protected:
  NetworkFieldEnsemble(const Grid<Coords::dim>& grid, const Coords& coords) : fields_(grid, coords) {}

  /// One packing into the fields, its stranded weight and the count; returns its R vectors.
  template <int D>
  ParticleVectors<D> add_packing(const ContactNetwork<D>& net, const RandomWalkResult& walk) {
    auto R = fields_.add(net, walk);
    stranded_ += walk.source_weight > 0 ? walk.stranded_weight() / walk.source_weight : 0.0;
    ++realizations_;
    return R;
  }
  void merge_packings(const NetworkFieldEnsemble& o) {
    fields_.merge(o.fields_);
    stranded_ += o.stranded_;
    realizations_ += o.realizations_;
  }

  NetworkFields<Coords> fields_;
  double stranded_ = 0;
  std::size_t realizations_ = 0;
};

/// The records every ensemble configuration shares, the grid of its NetworkFields:
/// config.d_p, config.cell, config.half_width, config.height, config.base_top, in this
/// order (PileEnsembleConfig, SiloEnsembleConfig; io/archive.hpp).
template <class Ar, class Config>
void archive_grid_config(Ar& ar, Config& c) {
  ar("config.d_p", c.d_p);
  ar("config.cell", c.cell);
  ar("config.half_width", c.half_width);
  ar("config.height", c.height);
  ar("config.base_top", c.base_top);
}

/// A count held as std::size_t, through a u64 record (the same bytes on every platform).
template <class Ar>
void archive_count(Ar& ar, const char* name, std::size_t& n) {
  std::uint64_t v = n;
  ar(name, v);
  if constexpr (Ar::loading) n = static_cast<std::size_t>(v);
}

}  // namespace grainline::analysis
