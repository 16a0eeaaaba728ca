#pragma once
// LAMMPS text dumps -> ContactNetwork, so LAMMPS packings get every grainline analysis.
//
// Atom dump (`dump custom`): `ITEM: ATOMS id type x y z radius [mass|density] ...`.
// Columns are found by name, in any order: id; type (optional: then every particle gets
// default_role); x|xu|xs|xsu and likewise y, z (z is dropped in 2D; scaled coordinates
// are unscaled with the box); radius or diameter; mass (weight = m g) or density (weight
// = rho 4/3 pi r^3 g, spheres also in 2D as in the paper) or neither (the caller's
// density). Other columns are ignored.
//
// Local dump of pair contacts (`dump local`), the recipe this reader defaults to:
//   compute pid all property/local patom1 patom2
//   compute pfc all pair/local dist force fx fy fz p1 p2 p3
//   dump    2 all local N pairs.dump c_pid[1] c_pid[2] c_pfc[1] c_pfc[2] c_pfc[3] &
//           c_pfc[4] c_pfc[5] c_pfc[6] c_pfc[7] c_pfc[8]
//   dump_modify 2 format float %.17g      (also on the atom dump: full precision)
// Other names are set in LammpsLocalColumns. `pair/local` lists every pair inside the
// neighbour cutoff, touching or not, so pairs are filtered (overlap > tolerance, or a
// non-zero force). The dist and force-vector columns are cross-checked against the atom
// positions, which catches dumps of different timesteps or a wrong column mapping.
//
// Errors: anything malformed or truncated throws grainline::Error as
// "file:line:column: what is wrong" (column = 1-based character position, plus the
// column's name), and nothing half-read is returned.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "grainline/analysis/contact_network.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::io {

/// Names of the local dump's columns (its `ITEM: ENTRIES` header). An empty name means
/// "the dump has no such column"; a non-empty name that the dump lacks is an error.
struct LammpsLocalColumns {
  std::string atom1 = "c_pid[1]";  // property/local patom1: atom id of a
  std::string atom2 = "c_pid[2]";  // property/local patom2: atom id of b
  std::string distance = "c_pfc[1]";  // pair/local dist: |x_a - x_b|
  std::string force = "c_pfc[2]";     // pair/local force: normal force, > 0 repulsive
  // pair/local fx fy fz: (x_a - x_b) F / r, i.e. the normal force on a; checked only.
  std::array<std::string, 3> force_vector = {"c_pfc[3]", "c_pfc[4]", "c_pfc[5]"};
  // gran/hooke/history p1 p2 p3: tangential force on a.
  std::array<std::string, 3> tangential = {"c_pfc[6]", "c_pfc[7]", "c_pfc[8]"};
};

/// Which pairs of a local dump are contacts.
enum class PairFilter : std::uint8_t {
  overlap,  // R_a + R_b - dist > overlap_tolerance (dist from its column, else positions)
  force,    // the force column is non-zero (pair styles return 0 for pairs not touching)
};

struct LammpsReadOptions {
  std::optional<std::int64_t> timestep;  // the frame to read; unset: the last one
  std::map<int, Role> type_roles;        // atom type -> role; types not listed get:
  Role default_role = Role::bulk;
  double density = k_paper_density;      // kg/m^3, when the dump has no mass / density
  double gravity = k_standard_gravity;   // m/s^2, weight = m g
  LammpsLocalColumns local;
  PairFilter filter = PairFilter::overlap;
  double overlap_tolerance = 0;          // m, >= 0
  std::optional<double> normal_stiffness;  // F_n = k_n overlap when there is no force column
  /// Cross-checks: |dist - |x_ab|| <= tol (R_a + R_b); angle between the force vector
  /// and the line of centres <= tol (rad). Wide enough for %g (6-digit) dumps.
  double consistency_tolerance = 1e-3;
};

struct LammpsBox {
  std::array<double, 3> lo{}, hi{};
  std::array<bool, 3> periodic{};
  bool triclinic = false;
};

/// One frame of an atom dump (and of its local dump), as a network.
template <int D>
struct LammpsFrame {
  std::int64_t timestep = 0;
  std::optional<double> time;             // `ITEM: TIME` (dump_modify time yes), if present
  LammpsBox box;
  analysis::ContactNetwork<D> network;    // particles sorted by atom id; order = atom id
  std::vector<std::int64_t> ids;          // atom id of each particle
  std::vector<int> types;                 // atom type of each particle (0 without a column)
  std::size_t pairs_listed = 0;           // rows of the local dump frame
  std::size_t pairs_duplicate = 0;        // rows naming a pair already read (dropped)
};

/// What one frame of a dump file holds, found by indexing the file.
struct DumpFrameInfo {
  std::int64_t timestep = 0;
  std::optional<double> time;
  std::string kind;                  // "ATOMS" or "ENTRIES"
  std::vector<std::string> columns;  // names on the ATOMS / ENTRIES line
  std::int64_t rows = 0;             // NUMBER OF ATOMS / ENTRIES
  bool has_box = false;
  LammpsBox box;
  std::size_t header_line = 0;  // line of the frame's first ITEM
  std::size_t columns_line = 0;  // line of ITEM: ATOMS / ENTRIES
  std::streamoff data_offset = 0;  // byte offset of the first row
};

namespace detail {

inline bool starts_with(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(0, p.size()) == p;
}

inline std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

inline void split(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    if (i >= s.size()) break;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    out.push_back(s.substr(b, i - b));
  }
}

/// Reads a dump line by line, knowing where it is, and phrases errors as file:line:col.
class DumpCursor {
 public:
  explicit DumpCursor(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    size_ = std::filesystem::file_size(path_, ec);
    require(!ec, "cannot read LAMMPS dump '", path_, "': ", ec.message());
    in_.open(path_, std::ios::binary);
    require(static_cast<bool>(in_), "cannot open LAMMPS dump '", path_, "'");
  }

  bool next() {
    if (!std::getline(in_, line_)) return false;
    ++line_no_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    return true;
  }
  const std::string& line() const { return line_; }
  std::size_t line_no() const { return line_no_; }
  std::streamoff tell() { return static_cast<std::streamoff>(in_.tellg()); }
  std::uintmax_t size() const { return size_; }
  const std::string& path() const { return path_; }
  void seek(std::streamoff offset, std::size_t line_no_before) {
    in_.clear();
    in_.seekg(offset);
    require(static_cast<bool>(in_), path_, ": cannot seek to byte ", offset);
    line_no_ = line_no_before;
  }
  /// 1-based character column of a view into line().
  std::size_t column_of(std::string_view field) const {
    return static_cast<std::size_t>(field.data() - line_.data()) + 1;
  }

  template <class... Args>
  [[noreturn]] void error_at(std::size_t line, std::size_t col, Args&&... args) const {
    fail(path_, ":", line, ":", col, ": ", std::forward<Args>(args)...);
  }
  template <class... Args>
  [[noreturn]] void error(std::size_t col, Args&&... args) const {
    error_at(line_no_, col, std::forward<Args>(args)...);
  }

  double number(std::string_view f, std::string_view name) const {
    double v = 0;
    const auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (ec == std::errc::result_out_of_range)
      error(column_of(f), "column '", name, "': '", f, "' is out of the range of a double");
    if (ec != std::errc() || p != f.data() + f.size())
      error(column_of(f), "column '", name, "': expected a number, found '", f, "'");
    if (!std::isfinite(v))
      error(column_of(f), "column '", name, "': '", f, "' is not a finite number");
    return v;
  }
  std::int64_t integer(std::string_view f, std::string_view name) const {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (ec != std::errc() || p != f.data() + f.size())
      error(column_of(f), "column '", name, "': expected an integer, found '", f, "'");
    return v;
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  std::size_t line_no_ = 0;
  std::uintmax_t size_ = 0;
};

}  // namespace detail

/// An indexed LAMMPS text dump: opening it reads the frame headers and checks that every
/// frame has the rows it announces; rows are parsed only for the frames asked for.
class LammpsDumpFile {
 public:
  explicit LammpsDumpFile(std::string path) : cur_(std::move(path)) { index(); }

  const std::string& path() const { return cur_.path(); }
  const std::vector<DumpFrameInfo>& frames() const { return frames_; }

  /// Index of the frame at `timestep` (the last such frame if it repeats), or of the last
  /// frame when unset.
  std::size_t find(std::optional<std::int64_t> timestep) const {
    require(!frames_.empty(), path(), ": the dump has no frames");
    if (!timestep) return frames_.size() - 1;
    for (std::size_t i = frames_.size(); i-- > 0;)
      if (frames_[i].timestep == *timestep) return i;
    std::string list;
    for (std::size_t i = 0; i < frames_.size() && i < 12; ++i)
      list += (i ? ", " : "") + std::to_string(frames_[i].timestep);
    if (frames_.size() > 12) list += ", ...";
    fail(path(), ": no frame at timestep ", *timestep, " (the dump has ", frames_.size(),
         " frames, timesteps ", list, ")");
  }

  /// Column number of `name` in frame f, or -1.
  int column(std::size_t f, std::string_view name) const {
    const auto& c = frames_.at(f).columns;
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c[k] == name) return static_cast<int>(k);
    return -1;
  }
  /// Like column(), but an error naming the dump's columns if absent.
  int required_column(std::size_t f, std::string_view name, std::string_view hint) const {
    const int k = column(f, name);
    if (k < 0) {
      const auto& info = frames_.at(f);
      std::string have;
      for (const auto& c : info.columns) have += " " + c;
      cur_.error_at(info.columns_line, 1, "ITEM: ", info.kind, " has no column '", name,
                    "' (its columns:", have, "); ", hint);
    }
    return k;
  }

  /// Calls f(cursor, fields) for every row of frame `fi`, in file order; `fields` are
  /// views into the current line, one per header column (a row with more or fewer values
  /// than the header has columns is an error).
  template <class F>
  void for_each_row(std::size_t fi, F&& f) {
    const auto& info = frames_.at(fi);
    cur_.seek(info.data_offset, info.columns_line);
    const std::size_t ncol = info.columns.size();
    for (std::int64_t r = 0; r < info.rows; ++r) {
      if (!cur_.next())
        cur_.error_at(cur_.line_no(), 1, "file ends inside the ", info.kind, " rows");
      detail::split(cur_.line(), fields_);
      if (fields_.size() != ncol) {
        const std::size_t col = fields_.size() < ncol
                                    ? cur_.line().size() + 1
                                    : cur_.column_of(fields_[ncol]);
        cur_.error(col, "row has ", fields_.size(), " values but 'ITEM: ", info.kind,
                   "' (line ", info.columns_line, ") names ", ncol,
                   " columns: truncated or malformed line");
      }
      f(cur_, static_cast<const std::vector<std::string_view>&>(fields_));
    }
  }

  const detail::DumpCursor& cursor() const { return cur_; }

 private:
  void expect_value_line(std::string_view item) {
    if (!cur_.next())
      cur_.error_at(cur_.line_no(), 1, "file ends after 'ITEM: ", item,
                    "': truncated dump");
  }

  void index() {
    std::vector<std::string_view> f;
    bool any_item = false;
    while (cur_.next()) {
      if (detail::trim(cur_.line()).empty()) continue;  // blank lines between frames
      if (!detail::starts_with(cur_.line(), "ITEM:"))
        cur_.error(1, any_item ? "expected an 'ITEM:' line (a frame header), found '"
                               : "not a LAMMPS text dump: expected 'ITEM: TIMESTEP', found '",
                   cur_.line().substr(0, 40), "'");
      any_item = true;
      DumpFrameInfo info;
      info.header_line = cur_.line_no();
      bool have_step = false, have_rows = false;
      for (;;) {
        const std::string item(detail::trim(std::string_view(cur_.line()).substr(5)));
        const std::size_t item_line = cur_.line_no();
        if (item == "UNITS") {
          expect_value_line(item);
        } else if (item == "TIME") {
          expect_value_line(item);
          info.time = cur_.number(detail::trim(cur_.line()), "TIME");
        } else if (item == "TIMESTEP") {
          if (have_step) cur_.error(1, "second 'ITEM: TIMESTEP' in the frame of line ",
                                    info.header_line, " before its ATOMS / ENTRIES rows");
          expect_value_line(item);
          info.timestep = cur_.integer(detail::trim(cur_.line()), "TIMESTEP");
          have_step = true;
        } else if (detail::starts_with(item, "NUMBER OF ")) {
          expect_value_line(item);
          const std::string_view v = detail::trim(cur_.line());
          info.rows = cur_.integer(v, item);
          if (info.rows < 0 || info.rows > INT32_MAX)
            cur_.error(cur_.column_of(v), "'ITEM: ", item, "' is ", info.rows,
                       ": must be between 0 and 2^31 - 1");
          have_rows = true;
        } else if (detail::starts_with(item, "BOX BOUNDS")) {
          detail::split(std::string_view(item).substr(10), f);
          info.box.triclinic = f.size() >= 3 && f[0] == "xy";
          const std::size_t flags = info.box.triclinic ? 3 : 0;
          for (int k = 0; k < 3; ++k)
            info.box.periodic[k] = f.size() > flags + k && f[flags + k] == "pp";
          for (int k = 0; k < 3; ++k) {
            expect_value_line(item);
            detail::split(cur_.line(), f);
            if (f.size() < 2)
              cur_.error(cur_.line().size() + 1, "box bounds line needs 'lo hi', found '",
                         cur_.line(), "'");
            info.box.lo[k] = cur_.number(f[0], "box lo");
            info.box.hi[k] = cur_.number(f[1], "box hi");
          }
          info.has_box = true;
        } else if (detail::starts_with(item, "ATOMS") || detail::starts_with(item, "ENTRIES")) {
          info.kind = detail::starts_with(item, "ATOMS") ? "ATOMS" : "ENTRIES";
          info.columns_line = item_line;
          detail::split(std::string_view(item).substr(info.kind.size()), f);
          for (auto c : f) info.columns.emplace_back(c);
          if (!have_step) cur_.error(1, "'ITEM: ", info.kind, "' before 'ITEM: TIMESTEP'");
          if (!have_rows)
            cur_.error(1, "'ITEM: ", info.kind, "' before 'ITEM: NUMBER OF ", info.kind, "'");
          if (info.columns.empty()) cur_.error(1, "'ITEM: ", info.kind, "' names no columns");
          info.data_offset = cur_.tell();
          // Each value takes at least one character and one separator: a count the rest
          // of the file cannot hold is wrong, and is rejected before anything is sized by it.
          const auto left = static_cast<std::uintmax_t>(
              std::max<std::streamoff>(0, static_cast<std::streamoff>(cur_.size()) - info.data_offset));
          const std::uintmax_t fit = left / (2 * info.columns.size());
          if (static_cast<std::uintmax_t>(info.rows) > fit)
            cur_.error_at(item_line, 1, "the frame announces ", info.rows, " ", info.kind,
                          " rows of ", info.columns.size(), " columns, but only ", left,
                          " bytes follow (room for at most ", fit,
                          " rows): wrong count or truncated dump");
          for (std::int64_t r = 0; r < info.rows; ++r) {
            if (!cur_.next())
              cur_.error_at(cur_.line_no() + 1, 1, "file ends after ", r, " of the ", info.rows,
                            " ", info.kind, " rows that the frame of line ", info.header_line,
                            " announces: truncated dump");
            if (detail::starts_with(cur_.line(), "ITEM:"))
              cur_.error(1, "a new ITEM starts after ", r, " of the ", info.rows, " ",
                         info.kind, " rows that the frame of line ", info.header_line,
                         " announces: truncated frame or wrong count");
          }
          break;
        } else {
          cur_.error(1, "unknown item 'ITEM: ", item, "'");
        }
        if (!cur_.next())
          cur_.error_at(cur_.line_no() + 1, 1, "file ends inside the header of the frame "
                        "that starts at line ", info.header_line, ": truncated dump");
        if (!detail::starts_with(cur_.line(), "ITEM:"))
          cur_.error(1, "expected an 'ITEM:' line, found '", cur_.line().substr(0, 40),
                     "': too many lines after the previous item");
      }
      frames_.push_back(std::move(info));
    }
    require(any_item, cur_.path(), ": empty file, not a LAMMPS text dump");
  }

  detail::DumpCursor cur_;
  std::vector<DumpFrameInfo> frames_;
  std::vector<std::string_view> fields_;
};

/// The timesteps of the frames of a dump, in file order.
inline std::vector<std::int64_t> lammps_dump_timesteps(const std::string& path) {
  LammpsDumpFile file(path);
  std::vector<std::int64_t> out;
  for (const auto& f : file.frames()) out.push_back(f.timestep);
  return out;
}

namespace detail {

template <int D>
LammpsFrame<D> read_atoms(LammpsDumpFile& file, std::size_t fi, const LammpsReadOptions& opt) {
  require(std::isfinite(opt.gravity) && opt.gravity > 0,
          "read_lammps_dump: gravity must be > 0 (got ", opt.gravity, ")");
  require(std::isfinite(opt.density) && opt.density > 0,
          "read_lammps_dump: density must be > 0 (got ", opt.density, ")");
  const auto& info = file.frames().at(fi);
  const auto& cur = file.cursor();
  if (info.kind != "ATOMS")
    cur.error_at(info.columns_line, 1, "expected an atom dump ('ITEM: ATOMS ...'), found 'ITEM: ",
                 info.kind, "': is this the local dump?");
  auto find_any = [&](std::initializer_list<const char*> names) -> std::pair<int, std::string> {
    for (const char* n : names)
      if (const int k = file.column(fi, n); k >= 0) return {k, n};
    return {-1, ""};
  };
  const int c_id = file.required_column(fi, "id", "dump the atom ids ('id')");
  const int c_type = file.column(fi, "type");
  std::array<int, D> c_pos{};
  std::array<bool, D> scaled{};
  static constexpr std::array<char, 3> axis = {'x', 'y', 'z'};
  for (int k = 0; k < D; ++k) {
    const std::string a(1, axis[k]);
    const auto [c, name] = find_any({a.c_str(), (a + "u").c_str(), (a + "s").c_str(),
                                     (a + "su").c_str()});
    if (c < 0) file.required_column(fi, a, "dump positions as x y z (or xu, xs, xsu)");
    c_pos[k] = c;
    scaled[k] = name.size() >= 2 && name[1] == 's';
    if (scaled[k]) {
      if (!info.has_box) cur.error_at(info.columns_line, 1, "scaled coordinate '", name,
                                      "' but the frame has no BOX BOUNDS");
      if (info.box.triclinic)
        cur.error_at(info.columns_line, 1, "scaled coordinates of a triclinic box are not "
                     "supported: dump x y z instead");
    }
  }
  // Plain variables, not structured bindings: the lambdas below capture them, which
  // C++20 allows but clang before 16 refuses.
  const auto radius_column = find_any({"radius", "diameter"});
  const int c_radius = radius_column.first;
  const std::string radius_name = radius_column.second;
  if (c_radius < 0) file.required_column(fi, "radius", "dump 'radius' or 'diameter'");
  const bool is_diameter = radius_name == "diameter";
  const auto mass_column = find_any({"mass", "density"});
  const int c_mass = mass_column.first;
  const std::string mass_name = mass_column.second;
  const bool is_density = mass_name == "density";

  LammpsFrame<D> out;
  out.timestep = info.timestep;
  out.time = info.time;
  out.box = info.box;
  struct Row {
    std::int64_t id;
    int type;
    Vec<D> x;
    double radius, weight;
    std::size_t line;
  };
  std::vector<Row> rows;
  rows.reserve(static_cast<std::size_t>(info.rows));  // bounded by the file size (index())
  file.for_each_row(fi, [&](const DumpCursor& c, const std::vector<std::string_view>& f) {
    Row r;
    r.line = c.line_no();
    r.id = c.integer(f[c_id], "id");
    if (r.id < 0) c.error(c.column_of(f[c_id]), "column 'id': atom id ", r.id, " is negative");
    r.type = 0;
    if (c_type >= 0) {
      const std::int64_t t = c.integer(f[c_type], "type");
      if (t < 0 || t > INT32_MAX) c.error(c.column_of(f[c_type]), "column 'type': ", t,
                                          " is not a LAMMPS atom type");
      r.type = static_cast<int>(t);
    }
    for (int k = 0; k < D; ++k) {
      const std::string_view v = f[c_pos[k]];
      double x = c.number(v, info.columns[c_pos[k]]);
      if (scaled[k]) x = info.box.lo[k] + x * (info.box.hi[k] - info.box.lo[k]);
      r.x[k] = x;
    }
    const double rr = c.number(f[c_radius], radius_name);
    if (!(rr > 0)) c.error(c.column_of(f[c_radius]), "column '", radius_name, "': ", rr,
                           " must be > 0");
    r.radius = is_diameter ? rr / 2 : rr;
    double mass = 0;
    if (c_mass >= 0) {
      const double m = c.number(f[c_mass], mass_name);
      if (!(m > 0)) c.error(c.column_of(f[c_mass]), "column '", mass_name, "': ", m,
                            " must be > 0");
      mass = is_density ? sphere_mass(r.radius, m) : m;
    } else {
      mass = sphere_mass(r.radius, opt.density);
    }
    r.weight = mass * opt.gravity;
    rows.push_back(r);
  });
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].id == rows[i - 1].id)
      cur.error_at(rows[i].line, 1, "atom id ", rows[i].id, " appears twice in the frame "
                   "(also at line ", rows[i - 1].line, ")");
  auto& net = out.network;
  const std::size_t n = rows.size();
  net.position.resize(n);
  net.radius.resize(n);
  net.weight.resize(n);
  net.role.resize(n);
  net.order.resize(n);
  out.ids.resize(n);
  out.types.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Row& r = rows[i];
    net.position[i] = r.x;
    net.radius[i] = r.radius;
    net.weight[i] = r.weight;
    const auto it = opt.type_roles.find(r.type);
    net.role[i] = it != opt.type_roles.end() ? it->second : opt.default_role;
    net.order[i] = static_cast<std::uint64_t>(r.id);
    out.ids[i] = r.id;
    out.types[i] = r.type;
  }
  net.gravity_direction = -up<D>();  // LAMMPS: gravity along -y in 2D, by convention -z in 3D
  return out;
}

template <int D>
void read_pairs(LammpsDumpFile& file, LammpsFrame<D>& frame, const LammpsReadOptions& opt) {
  require(std::isfinite(opt.overlap_tolerance) && opt.overlap_tolerance >= 0,
          "read_lammps_dump: overlap_tolerance must be finite and >= 0");
  require(opt.consistency_tolerance > 0, "read_lammps_dump: consistency_tolerance must be > 0");
  if (opt.normal_stiffness)
    require(std::isfinite(*opt.normal_stiffness) && *opt.normal_stiffness > 0,
            "read_lammps_dump: normal_stiffness must be > 0");
  const std::size_t fi = file.find(frame.timestep);
  const auto& info = file.frames()[fi];
  const auto& cur = file.cursor();
  if (info.kind != "ENTRIES")
    cur.error_at(info.columns_line, 1, "expected a local dump ('ITEM: ENTRIES ...'), found "
                 "'ITEM: ", info.kind, "': is this the atom dump?");
  const auto& cols = opt.local;
  const char* hint = "name the columns in LammpsReadOptions::local (an empty name: not dumped)";
  auto optional_column = [&](const std::string& name) {
    return name.empty() ? -1 : file.required_column(fi, name, hint);
  };
  const int c_a = file.required_column(fi, cols.atom1, hint);
  const int c_b = file.required_column(fi, cols.atom2, hint);
  const int c_dist = optional_column(cols.distance);
  const int c_force = optional_column(cols.force);
  std::array<int, D> c_fvec{}, c_ft{};
  bool has_fvec = true, has_ft = true;
  for (int k = 0; k < D; ++k) {
    c_fvec[k] = optional_column(cols.force_vector[k]);
    c_ft[k] = optional_column(cols.tangential[k]);
    has_fvec = has_fvec && c_fvec[k] >= 0;
    has_ft = has_ft && c_ft[k] >= 0;
  }
  if (opt.filter == PairFilter::force && c_force < 0)
    fail(file.path(), ": PairFilter::force needs a force column (LammpsLocalColumns::force)");

  auto& net = frame.network;
  const auto& ids = frame.ids;
  const bool min_image = !frame.box.triclinic;
  auto index_of = [&](const DumpCursor& c, std::string_view f, const std::string& name) {
    const std::int64_t id = c.integer(f, name);
    const auto it = std::lower_bound(ids.begin(), ids.end(), id);
    if (it == ids.end() || *it != id)
      c.error(c.column_of(f), "column '", name, "': atom id ", id,
              " is not in the atom dump at timestep ", frame.timestep);
    return static_cast<std::int32_t>(it - ids.begin());
  };
  std::vector<analysis::NetworkContact<D>> contacts;
  file.for_each_row(fi, [&](const DumpCursor& c, const std::vector<std::string_view>& f) {
    ++frame.pairs_listed;
    std::int32_t a = index_of(c, f[c_a], cols.atom1);
    std::int32_t b = index_of(c, f[c_b], cols.atom2);
    if (a == b) c.error(c.column_of(f[c_b]), "pair of atom ", ids[a], " with itself");
    Vec<D> xab = net.position[b] - net.position[a];
    if (min_image)
      for (int k = 0; k < D; ++k)
        if (frame.box.periodic[k]) {
          const double len = frame.box.hi[k] - frame.box.lo[k];
          xab[k] -= len * std::round(xab[k] / len);
        }
    const double d = xab.norm();
    const double rsum = net.radius[a] + net.radius[b];
    double dist = d;
    if (c_dist >= 0) {
      dist = c.number(f[c_dist], cols.distance);
      if (std::abs(dist - d) > opt.consistency_tolerance * rsum)
        c.error(c.column_of(f[c_dist]), "column '", cols.distance, "': distance ", dist,
                " of atoms ", ids[a], " and ", ids[b], " but their positions are ", d,
                " apart: are the atom and local dumps from the same run and timestep?");
    }
    const double overlap = rsum - dist;
    const double force = c_force >= 0 ? c.number(f[c_force], cols.force) : 0.0;
    const bool keep = opt.filter == PairFilter::force ? force != 0.0
                                                      : overlap > opt.overlap_tolerance;
    if (!keep) return;
    if (!(d > 0)) c.error(c.column_of(f[c_a]), "atoms ", ids[a], " and ", ids[b],
                          " are at the same position: no contact normal");
    analysis::NetworkContact<D> k;
    k.normal = xab / d;
    k.overlap = overlap;
    if (c_force >= 0) k.fn = force;
    else if (opt.normal_stiffness) k.fn = *opt.normal_stiffness * overlap;
    if (has_fvec && force != 0.0) {
      // pair/local fx = (x_a - x_b) fpair and force = r fpair: fvec / force = -n_ab.
      Vec<D> fv;
      for (int q = 0; q < D; ++q) fv[q] = c.number(f[c_fvec[q]], cols.force_vector[q]);
      const double err = (fv / force + k.normal).norm();
      if (!(err <= opt.consistency_tolerance))
        c.error(c.column_of(f[c_fvec[0]]), "force vector of atoms ", ids[a], " and ", ids[b],
                " is not along their line of centres (off by ", err, " rad): are the atom "
                "and local dumps from the same timestep, and the columns named right?");
    }
    if (has_ft)
      for (int q = 0; q < D; ++q) k.ft[q] = c.number(f[c_ft[q]], cols.tangential[q]);
    if (a > b) {  // store a < b: the normal and the force on a change sides
      std::swap(a, b);
      k.normal = -k.normal;
      k.ft = -k.ft;
    }
    k.a = a;
    k.b = b;
    contacts.push_back(k);
  });
  std::stable_sort(contacts.begin(), contacts.end(), [](const auto& x, const auto& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  net.contacts.clear();
  net.contacts.reserve(contacts.size());
  for (const auto& k : contacts) {
    if (!net.contacts.empty() && net.contacts.back().a == k.a && net.contacts.back().b == k.b) {
      ++frame.pairs_duplicate;  // newton off across processors lists a pair twice
      continue;
    }
    net.contacts.push_back(k);
  }
}

}  // namespace detail

/// Reads one frame of an atom dump as a network without contacts (find them with
/// analysis::detect_contacts). The frame is options.timestep, or the last one.
template <int D>
LammpsFrame<D> read_lammps_dump(const std::string& atom_path, const LammpsReadOptions& opt = {}) {
  static_assert(D == 2 || D == 3, "read_lammps_dump: D must be 2 or 3");
  LammpsDumpFile atoms(atom_path);
  auto frame = detail::read_atoms<D>(atoms, atoms.find(opt.timestep), opt);
  frame.network.validate();
  return frame;
}

/// Reads one frame of an atom dump and the frame of the same timestep of a local dump of
/// pair contacts: a complete network.
template <int D>
LammpsFrame<D> read_lammps_dump(const std::string& atom_path, const std::string& local_path,
                                const LammpsReadOptions& opt = {}) {
  static_assert(D == 2 || D == 3, "read_lammps_dump: D must be 2 or 3");
  LammpsDumpFile atoms(atom_path);
  auto frame = detail::read_atoms<D>(atoms, atoms.find(opt.timestep), opt);
  LammpsDumpFile local(local_path);
  detail::read_pairs<D>(local, frame, opt);
  frame.network.validate();
  return frame;
}

}  // namespace grainline::io
