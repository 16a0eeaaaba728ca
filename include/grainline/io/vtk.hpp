#pragma once
// Legacy ASCII VTK polydata for ParaView: particles as vertices (point data radius, role,
// order, layering, R) and contacts as line cells (cell data F_n, overlap). In ParaView:
// Glyph (sphere, scale by radius) on the particles, Tube (radius by fn) on the contacts.
// 2D packings are written in the z = 0 plane.
#include <cstddef>
#include <fstream>
#include <ostream>
#include <string>

#include "grainline/network/contact_network.hpp"
#include "grainline/analysis/displacement.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/io/csv.hpp"

namespace grainline::io {

namespace detail {
template <int D>
void put_point3(std::ostream& os, const Vec<D>& x) {
  for (int k = 0; k < 3; ++k) {
    if (k) os << ' ';
    put_number(os, k < D ? x[k] : 0.0);
  }
  os << '\n';
}
inline void vtk_header(std::ostream& os, const char* title) {
  os << "# vtk DataFile Version 3.0\n" << title << "\nASCII\nDATASET POLYDATA\n";
}
}  // namespace detail

/// Particles as vertices; with `vectors`, R (VECTORS R) and the counted contacts too.
template <int D>
void write_particles_vtk(std::ostream& os, const analysis::ContactNetwork<D>& net,
                         const analysis::ParticleVectors<D>* vectors = nullptr) {
  net.validate();
  if (vectors)
    require(vectors->size() == net.size(), "write_particles_vtk: ", vectors->size(),
            " vectors for ", net.size(), " particles");
  const std::size_t n = net.size();
  detail::vtk_header(os, "grainline particles");
  os << "POINTS " << n << " double\n";
  for (const auto& x : net.position) detail::put_point3<D>(os, x);
  os << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) os << "1 " << i << '\n';
  os << "POINT_DATA " << n << '\n';
  os << "SCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (double r : net.radius) detail::put_number(os, r), os << '\n';
  os << "SCALARS role int 1\nLOOKUP_TABLE default\n";  // 0 bulk, 1 base, 2 wall
  for (auto r : net.role) os << static_cast<int>(r) << '\n';
  os << "SCALARS order double 1\nLOOKUP_TABLE default\n";
  for (auto o : net.order) detail::put_number(os, static_cast<double>(o)), os << '\n';
  os << "SCALARS layering double 1\nLOOKUP_TABLE default\n";
  for (double l : analysis::layering_order(net)) detail::put_number(os, l), os << '\n';
  if (vectors) {
    os << "SCALARS counted int 1\nLOOKUP_TABLE default\n";
    for (auto c : vectors->counted) os << c << '\n';
    os << "VECTORS R double\n";
    for (const auto& r : vectors->r) detail::put_point3<D>(os, r);
  }
}

template <int D>
void write_particles_vtk(const std::string& path, const analysis::ContactNetwork<D>& net,
                         const analysis::ParticleVectors<D>* vectors = nullptr) {
  detail::write_file(path, [&](std::ostream& os) { write_particles_vtk(os, net, vectors); });
}

/// Contacts as lines between particle centres; a plane contact is a line from the centre
/// to the contact point on the plane. Cell data: fn, overlap, plane (0 pair, 1 plane).
template <int D>
void write_contacts_vtk(std::ostream& os, const analysis::ContactNetwork<D>& net) {
  net.validate();
  const std::size_t n = net.size();
  std::size_t n_plane = 0;
  for (const auto& c : net.contacts) n_plane += c.with_plane();
  const std::size_t m = net.contacts.size();
  detail::vtk_header(os, "grainline contacts");
  os << "POINTS " << n + n_plane << " double\n";
  for (const auto& x : net.position) detail::put_point3<D>(os, x);
  for (const auto& c : net.contacts)
    if (c.with_plane())  // contact point: the centre moved by R_a - overlap towards the wall
      detail::put_point3<D>(
          os, Vec<D>(net.position[c.a] + (net.radius[c.a] - c.overlap) * c.normal));
  os << "LINES " << m << ' ' << 3 * m << '\n';
  std::size_t next_plane_point = n;
  for (const auto& c : net.contacts)
    os << "2 " << c.a << ' '
       << (c.with_plane() ? next_plane_point++ : static_cast<std::size_t>(c.b)) << '\n';
  os << "CELL_DATA " << m << '\n';
  os << "SCALARS fn double 1\nLOOKUP_TABLE default\n";
  for (const auto& c : net.contacts) detail::put_number(os, c.fn), os << '\n';
  os << "SCALARS overlap double 1\nLOOKUP_TABLE default\n";
  for (const auto& c : net.contacts) detail::put_number(os, c.overlap), os << '\n';
  os << "SCALARS plane int 1\nLOOKUP_TABLE default\n";
  for (const auto& c : net.contacts) os << (c.with_plane() ? 1 : 0) << '\n';
}

template <int D>
void write_contacts_vtk(const std::string& path, const analysis::ContactNetwork<D>& net) {
  detail::write_file(path, [&](std::ostream& os) { write_contacts_vtk(os, net); });
}

}  // namespace grainline::io
