#pragma once
// CSV out of the analysis, for scripts/ (matplotlib) and spreadsheets. Numbers are written
// in the shortest form that reads back to the same double; an undefined statistic is
// `nan`. One header row names the columns:
//
// Field (one row per cell, axis 0 fastest; A = the coordinates' axis names, e.g. x y, r z):
//   i j [k]                 cell index along each axis
//   A...                    cell centre
//   count weight            contributions; sum of kernel weights (= count for binning)
//   mean_A... var_A... stderr_A...     per component (a scalar field: mean var stderr)
//   realizations real_stderr_A...      realizations with data in the cell; standard error
//                                      of the mean across realizations
// Streamlines (one row per point): line point A... s reason
//   s = arc length from the seed; reason = why the line stopped (the same on every row).
// Particles (one row per particle): index id role radius weight layering A... and, with
//   vectors, R_A... counted (number of counted downward contacts).
// Contacts (one row per contact, as stored in the network):
//   contact a b plane kind      a: particle index; b: the other particle's index, or -1
//                               for a plane contact; plane: the plane's index, or -1;
//                               kind: pair or plane
//   p_A...                      contact point: on the line of centres, R_a - overlap/2
//                               from a's centre (pair) or R_a - overlap (plane)
//   n_A...                      unit normal from a towards b (towards the plane)
//   overlap fn ft_A...          overlap (m), normal force on a (N, > 0 repulsive: it acts
//                               along -n), tangential force on a (N)
#include <array>
#include <charconv>
#include <cstddef>
#include <fstream>
#include <ostream>
#include <string>
#include <system_error>
#include <type_traits>

#include "grainline/network/contact_network.hpp"
#include "grainline/analysis/displacement.hpp"
#include "grainline/analysis/field.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/analysis/streamline.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::io {

namespace detail {

/// Shortest round-trip text of a double ("nan", "inf" for those).
inline void put_number(std::ostream& os, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  os.write(buf, r.ptr - buf);
}

template <int G>
std::array<const char*, G> default_axis_names() {
  if constexpr (G == 2) return {"x", "y"};
  else return {"x", "y", "z"};
}

template <class Write>
void write_file(const std::string& path, Write&& write) {
  std::ofstream os(path);
  require(static_cast<bool>(os), "cannot write '", path, "': check that its directory exists");
  write(os);
  os.flush();
  require(static_cast<bool>(os), "writing '", path, "' failed (disk full?)");
}

}  // namespace detail

/// One row per cell: see the columns at the top of this header.
template <class FieldT>
void write_field_csv(std::ostream& os, const FieldT& field) {
  constexpr int G = FieldT::dim;
  constexpr int V = FieldT::value_dim;
  const auto axes = field.coords().axis_names();
  static constexpr std::array<const char*, 3> idx = {"i", "j", "k"};
  auto component = [&](const char* stat, int c) {
    os << ',' << stat;
    if constexpr (V > 1) os << '_' << axes[c];
  };
  for (int k = 0; k < G; ++k) os << (k ? "," : "") << idx[k];
  for (int k = 0; k < G; ++k) os << ',' << axes[k];
  os << ",count,weight";
  for (const char* stat : {"mean", "var", "stderr"})
    for (int c = 0; c < V; ++c) component(stat, c);
  os << ",realizations";
  for (int c = 0; c < V; ++c) component("real_stderr", c);
  os << '\n';
  const auto& grid = field.grid();
  for (std::size_t cell = 0; cell < field.size(); ++cell) {
    const auto ijk = grid.unflatten(cell);
    const auto centre = grid.center(cell);
    const auto s = field.stats(cell);
    for (int k = 0; k < G; ++k) os << (k ? "," : "") << ijk[k];
    for (int k = 0; k < G; ++k) os << ',', detail::put_number(os, centre[k]);
    os << ',' << s.count << ',';
    detail::put_number(os, s.weight);
    for (const auto* v : {&s.mean, &s.variance, &s.std_error})
      for (int c = 0; c < V; ++c) os << ',', detail::put_number(os, (*v)[c]);
    os << ',' << s.realizations;
    for (int c = 0; c < V; ++c) os << ',', detail::put_number(os, s.realization_std_error[c]);
    os << '\n';
  }
}

template <class FieldT>
void write_field_csv(const std::string& path, const FieldT& field) {
  detail::write_file(path, [&](std::ostream& os) { write_field_csv(os, field); });
}

/// One row per point of every line.
template <int G>
void write_streamlines_csv(std::ostream& os, const analysis::StreamlineSet<G>& set,
                           std::type_identity_t<std::array<const char*, G>> axes = detail::default_axis_names<G>()) {
  os << "line,point";
  for (int k = 0; k < G; ++k) os << ',' << axes[k];
  os << ",s,reason\n";
  for (std::size_t l = 0; l < set.lines.size(); ++l) {
    const auto& line = set.lines[l];
    const std::string_view reason = analysis::to_string(line.reason);
    double s = 0;
    for (std::size_t p = 0; p < line.points.size(); ++p) {
      if (p > 0) s += (line.points[p] - line.points[p - 1]).norm();
      os << l << ',' << p;
      for (int k = 0; k < G; ++k) os << ',', detail::put_number(os, line.points[p][k]);
      os << ',';
      detail::put_number(os, s);
      os << ',' << reason << '\n';
    }
  }
}

template <int G>
void write_streamlines_csv(const std::string& path, const analysis::StreamlineSet<G>& set,
                           std::type_identity_t<std::array<const char*, G>> axes = detail::default_axis_names<G>()) {
  detail::write_file(path, [&](std::ostream& os) { write_streamlines_csv(os, set, axes); });
}

/// One row per particle; with `vectors`, also R and the counted contacts.
template <int D>
void write_particles_csv(std::ostream& os, const analysis::ContactNetwork<D>& net,
                         const analysis::ParticleVectors<D>* vectors = nullptr) {
  net.validate();
  if (vectors)
    require(vectors->size() == net.size(), "write_particles_csv: ", vectors->size(),
            " vectors for ", net.size(), " particles");
  const auto axes = detail::default_axis_names<D>();
  const auto layer = analysis::layering_order(net);
  os << "index,id,role,radius,weight,layering";
  for (int k = 0; k < D; ++k) os << ',' << axes[k];
  if (vectors) {
    for (int k = 0; k < D; ++k) os << ",R_" << axes[k];
    os << ",counted";
  }
  os << '\n';
  for (std::size_t i = 0; i < net.size(); ++i) {
    os << i << ',' << net.order[i] << ',' << to_string(net.role[i]) << ',';
    detail::put_number(os, net.radius[i]);
    os << ',';
    detail::put_number(os, net.weight[i]);
    os << ',';
    detail::put_number(os, layer[i]);
    for (int k = 0; k < D; ++k) os << ',', detail::put_number(os, net.position[i][k]);
    if (vectors) {
      for (int k = 0; k < D; ++k) os << ',', detail::put_number(os, vectors->r[i][k]);
      os << ',' << vectors->counted[i];
    }
    os << '\n';
  }
}

template <int D>
void write_particles_csv(const std::string& path, const analysis::ContactNetwork<D>& net,
                         const analysis::ParticleVectors<D>* vectors = nullptr) {
  detail::write_file(path, [&](std::ostream& os) { write_particles_csv(os, net, vectors); });
}

/// One row per contact: see the columns at the top of this header.
template <int D>
void write_contacts_csv(std::ostream& os, const analysis::ContactNetwork<D>& net) {
  net.validate();
  const auto axes = detail::default_axis_names<D>();
  os << "contact,a,b,plane,kind";
  for (const char* prefix : {"p_", "n_"})
    for (int k = 0; k < D; ++k) os << ',' << prefix << axes[k];
  os << ",overlap,fn";
  for (int k = 0; k < D; ++k) os << ",ft_" << axes[k];
  os << '\n';
  for (std::size_t c = 0; c < net.contacts.size(); ++c) {
    const auto& k = net.contacts[c];
    const bool plane = k.with_plane();
    const double reach = net.radius[k.a] - (plane ? k.overlap : 0.5 * k.overlap);
    const Vec<D> point = net.position[k.a] + reach * k.normal;
    os << c << ',' << k.a << ',' << (plane ? -1 : k.b) << ',' << (plane ? k.plane_index() : -1) << ','
       << (plane ? "plane" : "pair");
    for (int d = 0; d < D; ++d) os << ',', detail::put_number(os, point[d]);
    for (int d = 0; d < D; ++d) os << ',', detail::put_number(os, k.normal[d]);
    os << ',';
    detail::put_number(os, k.overlap);
    os << ',';
    detail::put_number(os, k.fn);
    for (int d = 0; d < D; ++d) os << ',', detail::put_number(os, k.ft[d]);
    os << '\n';
  }
}

template <int D>
void write_contacts_csv(const std::string& path, const analysis::ContactNetwork<D>& net) {
  detail::write_file(path, [&](std::ostream& os) { write_contacts_csv(os, net); });
}

}  // namespace grainline::io
