#pragma once
// LAMMPS text dumps -> ContactNetwork, so LAMMPS packings get every grainline analysis.
//
// Atom dump (`dump custom`): `ITEM: ATOMS id type x y z radius [mass|density] ...`.
// Columns are found by name, in any order: id; type (optional); x|xu|xs|xsu and likewise
// y, z (z is dropped in 2D; scaled coordinates are unscaled with the box); radius or
// diameter; mass (weight = m g) or density (weight = rho 4/3 pi r^3 g, spheres also in 2D
// as in the paper) or neither (the caller's density). Other columns are ignored.
// Roles come from atom types (type_roles). A frame with no base or wall particle is
// refused unless allow_no_boundary is set: its weight would have nowhere to go (every
// grain "stranded" in the random walk).
//
// Local dump of pair contacts (`dump local`). The columns are recognised from the
// `ITEM: ENTRIES` line (detect_local_layouts):
//   - self-describing names (patom1|id1|atom1, patom2|id2|atom2, dist, force, fx fy fz,
//     p1 p2 p3), e.g. renamed by hand or by a newer LAMMPS's `dump_modify colname`;
//   - `c_P[1] c_P[2] c_F[1] ... c_F[n]`, the columns of
//       compute P all property/local patom1 patom2
//       compute F all pair/local KEYWORDS
//     with any compute ids. KEYWORDS are pair_local_keywords when given, else the
//     common layouts with n values (LAMMPS's documented examples and this library's
//     recipe `dist force fx fy fz p1 p2 p3`), each tried against the positions and the
//     first that passes every cross-check is taken (LammpsFrame::local_layout says which).
// F_n is the `force` column, else the pair force (fx, fy[, fz]) projected on the line of
// centres, else k_n overlap if normal_stiffness is set; a dump with none of these is
// refused (no silent zero forces). `pair/local` lists every pair inside the neighbour
// cutoff, touching or not, so pairs are filtered (overlap > tolerance, or a non-zero
// force). dist and the force vector are cross-checked against the atom positions, which
// catches dumps of different timesteps or a wrong column mapping.
//
// Frames: read one by index (frame) or timestep, or iterate over all with LammpsDump.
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

#include "grainline/network/contact_network.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::io {

/// Names of the local dump's columns (its `ITEM: ENTRIES` header). An empty name means
/// "the dump has no such column"; a non-empty name that the dump lacks is an error.
/// The defaults are this library's recipe (and what io/lammps_deck.hpp writes):
///   compute pid all property/local patom1 patom2
///   compute pfc all pair/local dist force fx fy fz p1 p2 p3
///   dump    2 all local N pairs.dump c_pid[1] c_pid[2] c_pfc[1] ... c_pfc[8]
struct LammpsLocalColumns {
  std::string atom1 = "c_pid[1]";  // property/local patom1: atom id of a
  std::string atom2 = "c_pid[2]";  // property/local patom2: atom id of b
  std::string distance = "c_pfc[1]";  // pair/local dist: |x_a - x_b|
  std::string force = "c_pfc[2]";     // pair/local force: normal force, > 0 repulsive
  // pair/local fx fy fz: (x_a - x_b) F / r, the pair force on a (gran styles: its normal part).
  std::array<std::string, 3> force_vector = {"c_pfc[3]", "c_pfc[4]", "c_pfc[5]"};
  // gran/hooke/history p1 p2 p3: tangential force on a.
  std::array<std::string, 3> tangential = {"c_pfc[6]", "c_pfc[7]", "c_pfc[8]"};

  /// No column at all (fill in what the dump has).
  static LammpsLocalColumns none() {
    LammpsLocalColumns c;
    c.atom1 = c.atom2 = c.distance = c.force = "";
    c.force_vector = c.tangential = {"", "", ""};
    return c;
  }

  /// The columns `c_P[1] c_P[2]` and `c_F[k]` of `compute P all property/local patom1
  /// patom2` and `compute F all pair/local KEYWORDS` (a compute of one keyword is dumped
  /// as `c_F`). Keywords: dist eng force fx fy fz pN; eng and pN beyond p3 are not used.
  static LammpsLocalColumns from_computes(std::string_view property_id, std::string_view pair_id,
                                          std::string_view pair_keywords);

  /// "atoms c_pid[1] c_pid[2], dist c_pfc[1], force c_pfc[2], ..." (what is read from where).
  std::string describe() const {
    std::string s = "atoms " + atom1 + " " + atom2;
    auto add = [&](const char* what, const std::string& name) {
      if (!name.empty()) s += std::string(", ") + what + " " + name;
    };
    add("dist", distance);
    add("force", force);
    static constexpr const char* fv[] = {"fx", "fy", "fz"};
    static constexpr const char* ft[] = {"p1", "p2", "p3"};
    for (int k = 0; k < 3; ++k) add(fv[k], force_vector[k]);
    for (int k = 0; k < 3; ++k) add(ft[k], tangential[k]);
    return s;
  }
};

/// Which pairs of a local dump are contacts.
enum class PairFilter : std::uint8_t {
  overlap,  // R_a + R_b - dist > overlap_tolerance (dist from its column, else positions)
  force,    // the normal force is non-zero (pair styles return 0 for pairs not touching)
};

struct LammpsReadOptions {
  /// The frame to read: by timestep, or by index in the atom dump (0 = first); neither:
  /// the last frame. Setting both is an error.
  std::optional<std::int64_t> timestep;
  std::optional<std::size_t> frame;
  std::map<int, Role> type_roles;        // atom type -> role; types not listed get:
  Role default_role = Role::bulk;
  /// A frame without any base or wall particle is refused (forgotten type_roles: the
  /// random walk would strand every grain); set this to read such a packing anyway.
  bool allow_no_boundary = false;
  double density = k_paper_density;      // kg/m^3, when the dump has no mass / density
  double gravity = k_standard_gravity;   // m/s^2, weight = m g
  /// Local dump columns; unset: recognised from the ENTRIES header (see the file comment).
  std::optional<LammpsLocalColumns> local;
  /// Keywords of the dump's `compute pair/local`, e.g. "dist fx fy fz", for dumps of
  /// `c_F[k]` columns whose layout is not one of the common ones.
  std::string pair_local_keywords;
  PairFilter filter = PairFilter::overlap;
  double overlap_tolerance = 0;          // m, >= 0
  /// F_n = k_n overlap, only for local dumps with neither a force nor a force vector (a
  /// dump that has one and this set is refused: which to believe would be a guess).
  std::optional<double> normal_stiffness;
  /// Cross-checks: |dist - |x_ab|| <= tol (R_a + R_b); angle between the force vector
  /// and the line of centres <= tol (rad); |force| = |force vector| to tol relative.
  /// Wide enough for %g (6-digit) dumps.
  double consistency_tolerance = 1e-3;
};

struct LammpsBox {
  std::array<double, 3> lo{}, hi{};
  std::array<bool, 3> periodic{};
  bool triclinic = false;
};

/// How F_n of a frame's contacts was obtained.
enum class NormalForceSource : std::uint8_t {
  none,          // no local dump read
  force_column,  // pair/local force
  force_vector,  // pair/local fx fy [fz] projected on the line of centres
  stiffness,     // normal_stiffness x overlap (an estimate, asked for)
};

/// One frame of an atom dump (and of its local dump), as a network.
template <int D>
struct LammpsFrame {
  std::size_t index = 0;                  // frame number in the atom dump (0 = first)
  std::int64_t timestep = 0;
  std::optional<double> time;             // `ITEM: TIME` (dump_modify time yes), if present
  LammpsBox box;
  analysis::ContactNetwork<D> network;    // particles sorted by atom id; order = atom id
  std::vector<std::int64_t> ids;          // atom id of each particle
  std::vector<int> types;                 // atom type of each particle (0 without a column)
  std::size_t pairs_listed = 0;           // rows of the local dump frame
  std::size_t pairs_duplicate = 0;        // rows naming a pair already read (dropped)
  std::string local_layout;               // which local columns were read as what
  NormalForceSource fn_source = NormalForceSource::none;
  /// Tangential forces were dumped (p1 p2 [p3] of a gran pair style). If not, every
  /// contact's ft is 0 and only the normal part of a contact force is known.
  bool has_tangential = false;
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

inline LammpsLocalColumns LammpsLocalColumns::from_computes(std::string_view property_id,
                                                            std::string_view pair_id,
                                                            std::string_view pair_keywords) {
  require(!property_id.empty() && !pair_id.empty(),
          "LammpsLocalColumns::from_computes: the compute ids must not be empty");
  std::vector<std::string_view> kw;
  detail::split(pair_keywords, kw);
  require(!kw.empty(), "LammpsLocalColumns::from_computes: no pair/local keywords given "
          "(e.g. \"dist force fx fy fz p1 p2 p3\")");
  LammpsLocalColumns c = none();
  const std::string p(property_id), f(pair_id);
  c.atom1 = "c_" + p + "[1]";
  c.atom2 = "c_" + p + "[2]";
  auto set = [&](std::string& slot, std::string_view k, const std::string& name) {
    require(slot.empty(), "LammpsLocalColumns::from_computes: keyword '", k,
            "' appears twice in '", pair_keywords, "'");
    slot = name;
  };
  for (std::size_t i = 0; i < kw.size(); ++i) {
    const std::string name =
        kw.size() == 1 ? "c_" + f : "c_" + f + "[" + std::to_string(i + 1) + "]";
    const std::string_view k = kw[i];
    if (k == "dist") set(c.distance, k, name);
    else if (k == "force") set(c.force, k, name);
    else if (k == "fx") set(c.force_vector[0], k, name);
    else if (k == "fy") set(c.force_vector[1], k, name);
    else if (k == "fz") set(c.force_vector[2], k, name);
    else if (k == "p1") set(c.tangential[0], k, name);
    else if (k == "p2") set(c.tangential[1], k, name);
    else if (k == "p3") set(c.tangential[2], k, name);
    else if (k == "eng" || (k.size() > 1 && k[0] == 'p' &&
                            k.find_first_not_of("0123456789", 1) == std::string_view::npos)) {
      // energy and further pair-style values: dumped, not needed
    } else {
      fail("LammpsLocalColumns::from_computes: '", k, "' is not a compute pair/local "
           "keyword (dist eng force fx fy fz pN)");
    }
  }
  return c;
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
  out.index = fi;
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
  std::map<int, std::size_t> type_count;
  bool any_boundary = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Row& r = rows[i];
    net.position[i] = r.x;
    net.radius[i] = r.radius;
    net.weight[i] = r.weight;
    const auto it = opt.type_roles.find(r.type);
    net.role[i] = it != opt.type_roles.end() ? it->second : opt.default_role;
    any_boundary = any_boundary || net.role[i] == Role::base || net.role[i] == Role::wall;
    net.order[i] = static_cast<std::uint64_t>(r.id);
    out.ids[i] = r.id;
    out.types[i] = r.type;
    ++type_count[r.type];
  }
  // Roles are where a LAMMPS user goes wrong silently: check them against the frame.
  auto types_present = [&] {
    std::string s;
    for (const auto& [t, k] : type_count)
      s += (s.empty() ? "" : ", ") + std::to_string(t) + " (" + std::to_string(k) + " atoms)";
    return c_type >= 0 ? "atom types " + s : std::string("no 'type' column");
  };
  for (const auto& [t, role] : opt.type_roles)
    if (c_type >= 0 && !type_count.count(t))
      fail(file.path(), ": timestep ", info.timestep, ": type_roles gives type ", t, " the role ",
           to_string(role), " but no atom has type ", t, " (", types_present(), ")");
  if (!any_boundary && !opt.allow_no_boundary && n > 0)
    fail(file.path(), ": timestep ", info.timestep, ": no atom is a base or wall particle (",
         types_present(), "; type_roles ", opt.type_roles.empty() ? "not set" : "set",
         "): with nothing to carry the load every grain would be stranded. Set "
         "LammpsReadOptions::type_roles (e.g. {{2, Role::base}} for a fix-freeze base of "
         "type 2), or allow_no_boundary = true to read a packing without one");
  net.gravity_direction = -up<D>();  // LAMMPS: gravity along -y in 2D, by convention -z in 3D
  return out;
}

/// Candidate readings of a local dump's columns, from its ENTRIES header (file comment).
struct LocalLayout {
  LammpsLocalColumns columns;
  std::string how;  // for messages and LammpsFrame::local_layout
};

inline std::vector<LocalLayout> detect_local_layouts(const LammpsDumpFile& file, std::size_t fi,
                                                     const std::string& pair_keywords) {
  const auto& info = file.frames().at(fi);
  const auto& cols = info.columns;
  auto has = [&](std::string_view n) { return file.column(fi, n) >= 0; };
  std::string all;
  for (const auto& c : cols) all += " " + c;
  // 1. Self-describing names.
  auto first_of = [&](std::initializer_list<const char*> names) -> std::string {
    for (const char* n : names)
      if (has(n)) return n;
    return "";
  };
  const std::string n1 = first_of({"patom1", "id1", "atom1"});
  const std::string n2 = first_of({"patom2", "id2", "atom2"});
  if (!n1.empty() && !n2.empty()) {
    LammpsLocalColumns c = LammpsLocalColumns::none();
    c.atom1 = n1;
    c.atom2 = n2;
    c.distance = first_of({"dist"});
    c.force = first_of({"force"});
    c.force_vector = {first_of({"fx"}), first_of({"fy"}), first_of({"fz"})};
    c.tangential = {first_of({"p1"}), first_of({"p2"}), first_of({"p3"})};
    return {{c, "named columns: " + c.describe()}};
  }
  // 2. Compute columns c_ID[k] (or c_ID for a one-value compute), grouped by compute id.
  struct Group {
    std::string id;
    std::vector<int> index;  // k of each column, 0 for a bare c_ID
  };
  std::vector<Group> groups;
  for (const auto& c : cols) {
    if (!starts_with(c, "c_") || c.size() < 3) continue;  // e.g. `index`, v_, f_: not ours
    std::string id = c.substr(2);
    int k = 0;
    if (const auto b = id.find('['); b != std::string::npos && id.back() == ']') {
      const std::string_view num = std::string_view(id).substr(b + 1, id.size() - b - 2);
      const auto [p, ec] = std::from_chars(num.data(), num.data() + num.size(), k);
      if (ec != std::errc() || p != num.data() + num.size() || k < 1) continue;
      id = id.substr(0, b);
    }
    auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& x) { return x.id == id; });
    if (g == groups.end()) groups.push_back({id, {}}), g = groups.end() - 1;
    g->index.push_back(k);
  }
  auto contiguous = [](const Group& g) {
    if (g.index.size() == 1 && g.index[0] == 0) return true;
    for (std::size_t i = 0; i < g.index.size(); ++i)
      if (g.index[i] != static_cast<int>(i) + 1) return false;
    return true;
  };
  const char* how_to =
      "; say what the compute pair/local computes with LammpsReadOptions::pair_local_keywords "
      "(its keywords in order, e.g. \"dist fx fy fz\"; contact_lines: --pair-local), or name "
      "the columns in LammpsReadOptions::local";
  auto refuse = [&](auto&&... why) {
    file.cursor().error_at(info.columns_line, 1, "cannot tell the columns of 'ITEM: ENTRIES",
                           all, "': ", why..., how_to);
  };
  const auto ids = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
    return g.index.size() == 2 && contiguous(g);
  });
  if (ids == groups.end())
    refuse("no atom-id columns (patom1 patom2, or c_P[1] c_P[2] of compute property/local)");
  std::vector<const Group*> rest;
  for (const auto& g : groups)
    if (&g != &*ids) rest.push_back(&g);
  if (rest.size() != 1)
    refuse(rest.empty() ? "no pair/local columns besides the atom ids c_" + ids->id
                        : "more than one compute besides the atom ids c_" + ids->id);
  const Group& pg = *rest.front();
  if (!contiguous(pg)) refuse("the columns of c_", pg.id, " are not [1], [2], ... in order");
  const std::size_t n = pg.index.size();
  if (!pair_keywords.empty()) {
    std::vector<std::string_view> kw;
    split(pair_keywords, kw);
    if (kw.size() != n)
      refuse("pair_local_keywords '", pair_keywords, "' has ", kw.size(), " keywords, the dump ",
             n, " columns of c_", pg.id);
    auto c = LammpsLocalColumns::from_computes(ids->id, pg.id, pair_keywords);
    return {{c, "compute pair/local " + pair_keywords + " (as given): " + c.describe()}};
  }
  // LAMMPS's documented pair/local examples and this library's recipe, by value count;
  // the most cross-checkable reading first (dist and force are checked against the
  // positions and the force vector; eng is not checked at all).
  static const std::vector<std::pair<std::size_t, const char*>> common = {
      {8, "dist force fx fy fz p1 p2 p3"}, {7, "dist fx fy fz p1 p2 p3"},
      {7, "force fx fy fz p1 p2 p3"},      {6, "dist eng force fx fy fz"},
      {5, "dist force fx fy fz"},          {5, "dist eng fx fy fz"},
      {4, "dist fx fy fz"},                {4, "force fx fy fz"},
      {3, "fx fy fz"},                     {3, "dist eng force"},
      {2, "dist force"}};
  std::vector<LocalLayout> out;
  for (const auto& [count, kw] : common)
    if (count == n) {
      auto c = LammpsLocalColumns::from_computes(ids->id, pg.id, kw);
      out.push_back({c, std::string("compute pair/local ") + kw + " (recognised from " +
                            std::to_string(n) + " columns c_" + pg.id + "): " + c.describe()});
    }
  if (out.empty()) refuse(n, " columns of c_", pg.id, " match no common pair/local layout");
  return out;
}

template <int D>
struct PairsRead {
  std::vector<analysis::NetworkContact<D>> contacts;
  std::size_t listed = 0, duplicate = 0;
  NormalForceSource fn_source = NormalForceSource::none;
  /// Tangential forces were dumped (p1 p2 [p3] of a gran pair style). If not, every
  /// contact's ft is 0 and only the normal part of a contact force is known.
  bool has_tangential = false;
};

/// The contacts of local-dump frame fi read with columns `cols`, checked against the
/// atom frame; throws on the first inconsistency (nothing is changed in `frame`).
template <int D>
PairsRead<D> read_pairs_with(LammpsDumpFile& file, std::size_t fi, const LammpsFrame<D>& frame,
                             const LammpsLocalColumns& cols, const LammpsReadOptions& opt,
                             const std::string& layout) {
  const std::string hint = "the columns were read as " + layout +
                           "; name them in LammpsReadOptions::local (an empty name: not dumped)";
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
  PairsRead<D> out;
  const bool dumped = c_force >= 0 || has_fvec;
  if (dumped && opt.normal_stiffness)
    fail(file.path(), ": the local dump has the normal force (", c_force >= 0 ? cols.force :
         cols.force_vector[0] + " ...", ") and normal_stiffness is set too: unset "
         "normal_stiffness to use the dumped force (it is only for dumps without one)");
  if (!dumped && !opt.normal_stiffness) {
    std::string have;
    for (const auto& c : file.frames()[fi].columns) have += " " + c;
    fail(file.path(), ": the local dump has no normal force: no 'force' column and no "
         "force vector (fx fy", D == 3 ? " fz" : "", ") among its columns (", have.substr(1),
         "; read as ", layout, "). Dump compute pair/local force (or fx fy fz), or set "
         "LammpsReadOptions::normal_stiffness to estimate F_n = k_n overlap");
  }
  out.has_tangential = has_ft;
  out.fn_source = c_force >= 0 ? NormalForceSource::force_column
                  : has_fvec   ? NormalForceSource::force_vector
                               : NormalForceSource::stiffness;
  if (opt.filter == PairFilter::force && !dumped)
    fail(file.path(), ": PairFilter::force needs the dumped normal force (a 'force' column "
         "or fx fy", D == 3 ? " fz" : "", "); the dump has neither");

  const auto& net = frame.network;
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
    ++out.listed;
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
                " apart: are the atom and local dumps from the same run and timestep, and "
                "the columns read right (", layout, ")?");
    }
    if (!(d > 0)) c.error(c.column_of(f[c_a]), "atoms ", ids[a], " and ", ids[b],
                          " are at the same position: no contact normal");
    const Vec<D> n = xab / d;  // from a to b
    const double overlap = rsum - dist;
    // F_n > 0 repulsive. pair/local writes fx = (x_a - x_b) F / r, so F = -f.n_ab.
    double fn = 0;
    bool touching_force = false;
    if (c_force >= 0) fn = c.number(f[c_force], cols.force);
    if (has_fvec) {
      Vec<D> fv;
      for (int q = 0; q < D; ++q) fv[q] = c.number(f[c_fvec[q]], cols.force_vector[q]);
      const double along = -fv.dot(n);
      const double norm = fv.norm();
      if (norm > 0) {
        const double off = (fv + along * n).norm() / norm;  // sine of the angle to the line
        if (!(off <= opt.consistency_tolerance))
          c.error(c.column_of(f[c_fvec[0]]), "force vector of atoms ", ids[a], " and ", ids[b],
                  " is not along their line of centres (off by ", off, " rad): are the atom "
                  "and local dumps from the same timestep, and the columns read right (",
                  layout, ")?");
      }
      if (c_force >= 0) {
        if (!(std::abs(along - fn) <= opt.consistency_tolerance * std::max(std::abs(fn), norm)))
          c.error(c.column_of(f[c_force]), "column '", cols.force, "': force ", fn, " of atoms ",
                  ids[a], " and ", ids[b], " but the force vector's normal part is ", along,
                  ": the columns are not read right (", layout, ")?");
      } else {
        fn = along;
      }
      touching_force = norm != 0.0;
    } else {
      touching_force = fn != 0.0;
    }
    if (c_force < 0 && !has_fvec) fn = *opt.normal_stiffness * overlap;
    const bool keep = opt.filter == PairFilter::force ? touching_force
                                                      : overlap > opt.overlap_tolerance;
    if (!keep) return;
    analysis::NetworkContact<D> k;
    k.normal = n;
    k.overlap = overlap;
    k.fn = fn;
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
  out.contacts.reserve(contacts.size());
  for (const auto& k : contacts) {
    if (!out.contacts.empty() && out.contacts.back().a == k.a && out.contacts.back().b == k.b) {
      ++out.duplicate;  // newton off across processors lists a pair twice
      continue;
    }
    out.contacts.push_back(k);
  }
  return out;
}

template <int D>
void read_pairs(LammpsDumpFile& file, std::size_t fi, LammpsFrame<D>& frame,
                const LammpsReadOptions& opt) {
  require(std::isfinite(opt.overlap_tolerance) && opt.overlap_tolerance >= 0,
          "read_lammps_dump: overlap_tolerance must be finite and >= 0");
  require(opt.consistency_tolerance > 0, "read_lammps_dump: consistency_tolerance must be > 0");
  if (opt.normal_stiffness)
    require(std::isfinite(*opt.normal_stiffness) && *opt.normal_stiffness > 0,
            "read_lammps_dump: normal_stiffness must be > 0");
  const auto& info = file.frames().at(fi);
  if (info.kind != "ENTRIES")
    file.cursor().error_at(info.columns_line, 1, "expected a local dump ('ITEM: ENTRIES ...'), "
                           "found 'ITEM: ", info.kind, "': is this the atom dump?");
  std::vector<LocalLayout> layouts;
  if (opt.local) {
    require(opt.pair_local_keywords.empty(), "read_lammps_dump: set either "
            "LammpsReadOptions::local or pair_local_keywords, not both");
    layouts.push_back({*opt.local, "LammpsReadOptions::local: " + opt.local->describe()});
  } else {
    layouts = detect_local_layouts(file, fi, opt.pair_local_keywords);
  }
  // One reading: its errors are the user's. Several (recognised by value count): the
  // first that passes every cross-check; if none does, say what each one hit.
  std::string tried;
  for (const auto& l : layouts) {
    try {
      auto r = read_pairs_with<D>(file, fi, frame, l.columns, opt, l.how);
      frame.network.contacts = std::move(r.contacts);
      frame.pairs_listed = r.listed;
      frame.pairs_duplicate = r.duplicate;
      frame.fn_source = r.fn_source;
      frame.has_tangential = r.has_tangential;
      frame.local_layout = l.how;
      return;
    } catch (const Error& e) {
      if (layouts.size() == 1) throw;
      tried += std::string("\n  ") + l.how + ": " + e.what();
    }
  }
  file.cursor().error_at(info.columns_line, 1, "no common compute pair/local layout fits the "
                         "local dump's columns and the atom positions; tried:", tried,
                         "\nGive the compute's keywords in LammpsReadOptions::pair_local_keywords"
                         " (contact_lines: --pair-local \"KEYWORDS\")");
}

}  // namespace detail

/// An atom dump and, optionally, its local dump of pair contacts, indexed once: read any
/// frame by index or timestep, or every frame in order. The local dump's frame is the one
/// at the same position when both dumps list the same timesteps, else the (last) one at
/// the same timestep.
template <int D>
class LammpsDump {
  static_assert(D == 2 || D == 3, "LammpsDump: D must be 2 or 3");

 public:
  explicit LammpsDump(std::string atom_path, LammpsReadOptions opt = {})
      : atoms_(std::move(atom_path)), opt_(std::move(opt)) {}
  LammpsDump(std::string atom_path, std::string local_path, LammpsReadOptions opt = {})
      : atoms_(std::move(atom_path)), local_(std::in_place, std::move(local_path)),
        opt_(std::move(opt)) {}

  std::size_t size() const { return atoms_.frames().size(); }
  std::vector<std::int64_t> timesteps() const {
    std::vector<std::int64_t> t;
    for (const auto& f : atoms_.frames()) t.push_back(f.timestep);
    return t;
  }
  const LammpsReadOptions& options() const { return opt_; }

  /// Frame `index` of the atom dump (0 = first).
  LammpsFrame<D> frame(std::size_t index) {
    require(index < size(), atoms_.path(), ": frame ", index, " asked for, the dump has ",
            size(), " frames (0 to ", size() == 0 ? 0 : size() - 1, ")");
    auto out = detail::read_atoms<D>(atoms_, index, opt_);
    if (local_) detail::read_pairs<D>(*local_, local_frame(index), out, opt_);
    out.network.validate();
    return out;
  }
  /// The (last) frame at this timestep.
  LammpsFrame<D> at_timestep(std::int64_t timestep) { return frame(atoms_.find(timestep)); }
  /// The frame the options name (frame or timestep), else the last.
  LammpsFrame<D> selected() {
    require(!(opt_.frame && opt_.timestep), "read_lammps_dump: set LammpsReadOptions::frame "
            "or timestep, not both");
    if (opt_.frame) return frame(*opt_.frame);
    return frame(atoms_.find(opt_.timestep));
  }
  /// Calls f(LammpsFrame<D>&&) for every frame, in file order.
  template <class F>
  void for_each(F&& f) {
    for (std::size_t i = 0; i < size(); ++i) f(frame(i));
  }

 private:
  std::size_t local_frame(std::size_t index) const {
    const auto& a = atoms_.frames();
    const auto& l = local_->frames();
    const bool aligned = a.size() == l.size() &&
                         std::equal(a.begin(), a.end(), l.begin(), [](const auto& x, const auto& y) {
                           return x.timestep == y.timestep;
                         });
    return aligned ? index : local_->find(a[index].timestep);
  }

  LammpsDumpFile atoms_;
  std::optional<LammpsDumpFile> local_;
  LammpsReadOptions opt_;
};

/// Reads one frame of an atom dump as a network without contacts (find them with
/// analysis::detect_contacts). The frame is options.frame or options.timestep, or the last.
template <int D>
LammpsFrame<D> read_lammps_dump(const std::string& atom_path, const LammpsReadOptions& opt = {}) {
  return LammpsDump<D>(atom_path, opt).selected();
}

/// Reads one frame of an atom dump and the frame of the same timestep of a local dump of
/// pair contacts: a complete network.
template <int D>
LammpsFrame<D> read_lammps_dump(const std::string& atom_path, const std::string& local_path,
                                const LammpsReadOptions& opt = {}) {
  return LammpsDump<D>(atom_path, local_path, opt).selected();
}

}  // namespace grainline::io
