#pragma once
// Ensembles that survive a kill and grow across runs: each finished realization is written
// at once as a small file of named records (io/archive.hpp), keyed by scene, protocol,
// grains, seed family and realization index; a rerun reads the ones present instead of
// pouring them again, and any later run, on this machine or another, merges them in
// realization order, which gives the same bits as one uninterrupted run. docs/ensembles.md
// describes the layout and the file format.
//
//   <root>/<scene>-<protocol>-n<grains>-seed<seed>/r000017.grle
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/deposition/ensemble.hpp"
#include "grainline/io/archive.hpp"

namespace grainline::deposition {

/// What makes two realizations members of the same ensemble. Realization k of an ensemble
/// is determined by (scene, protocol, grains, seed) and k (ensemble.hpp), so an ensemble
/// is extended by running more indices under the same key.
struct EnsembleKey {
  std::string scene;     // e.g. "pile2d_narrow": the case, its geometry and its analysis
  std::string protocol;  // e.g. "narrow_a": how it is poured
  std::uint64_t grains = 0;
  std::uint64_t seed = 1;  // the seed family (EnsembleOptions::seed)

  std::string folder() const {
    std::ostringstream s;
    s << scene << '-' << protocol << "-n" << grains << "-seed" << seed;
    return s.str();
  }
  template <class Ar>
  void archive(Ar& ar) {
    ar("scene", scene);
    ar("protocol", protocol);
    ar("grains", grains);
    ar("seed", seed);
  }
  bool operator==(const EnsembleKey&) const = default;
};

/// The on-disk format of one result (a realization, or a merged ensemble): magic and
/// version in the file header (io/binary.hpp), then named records.
inline constexpr const char* k_ensemble_magic = "grainline-ensemble";
inline constexpr std::uint32_t k_ensemble_format = 1;

/// Writes a result (anything with archive(), e.g. a PileEnsemble) with its key and the
/// realizations it holds [first, first + count), atomically (temporary file + rename).
template <class A>
void save_result(const std::string& path, const EnsembleKey& key, std::uint64_t first, std::uint64_t count,
                 const A& result) {
  io::ArchiveWriter w;
  w.nested("key", key);
  w("first_realization", first);
  w("realization_count", count);
  w.nested("result", result);
  w.save(path, k_ensemble_magic, k_ensemble_format);
}

/// What save_result wrote, loaded into `result` (a copy of an empty result of that type).
/// Refuses a file of another ensemble (key) or of other realizations than expected.
template <class A>
void load_result(const std::string& path, const EnsembleKey& key, std::uint64_t first, std::uint64_t count,
                 A& result) {
  auto r = io::ArchiveReader::load(path, k_ensemble_magic, k_ensemble_format, "ensemble file");
  EnsembleKey k;
  r.nested("key", k);
  require(k == key, "ensemble file '", path, "' belongs to ensemble ", k.folder(), ", not ", key.folder());
  std::uint64_t f = 0, n = 0;
  r("first_realization", f);
  r("realization_count", n);
  require(f == first && n == count, "ensemble file '", path, "' holds realizations ", f, " .. ", f + n,
          " (exclusive), not ", first, " .. ", first + count);
  r.nested("result", result);
}

/// The folder of one ensemble's realizations.
class RealizationStore {
 public:
  /// reuse: read the realizations present (resume, extend); overwrite: pour them all
  /// again, replacing their files (a --force run).
  enum class Mode { reuse, overwrite };

  RealizationStore(const std::string& root, EnsembleKey key, Mode mode = Mode::reuse)
      : key_(std::move(key)), mode_(mode) {
    require(!key_.scene.empty() && !key_.protocol.empty(), "RealizationStore: the key needs a scene and a protocol");
    for (char c : key_.folder())
      require(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.',
              "RealizationStore: '", key_.folder(), "' is not a plain folder name (letters, digits, - _ . only)");
    dir_ = (std::filesystem::path(root) / key_.folder()).string();
    // Ranks create it at once: only a folder that is still missing afterwards is an error.
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    require(std::filesystem::is_directory(dir_), "RealizationStore: cannot create folder '", dir_, "': ",
            ec.message());
  }

  const EnsembleKey& key() const { return key_; }
  const std::string& folder() const { return dir_; }
  std::string path(std::size_t k) const {
    char name[32];
    std::snprintf(name, sizeof name, "r%06zu.grle", k);
    return (std::filesystem::path(dir_) / name).string();
  }
  /// A finished realization is on disk to be reused (a run killed mid-write leaves only a
  /// temporary; in overwrite mode nothing counts as there).
  bool has(std::size_t k) const { return mode_ == Mode::reuse && std::filesystem::exists(path(k)); }
  /// Indices below `count` not on disk yet.
  std::vector<std::size_t> missing(std::size_t count) const {
    std::vector<std::size_t> m;
    for (std::size_t k = 0; k < count; ++k)
      if (!has(k)) m.push_back(k);
    return m;
  }
  template <class A>
  void save(std::size_t k, const A& result) const {
    save_result(path(k), key_, k, 1, result);
  }
  template <class A>
  A load(std::size_t k, A empty) const {
    load_result(path(k), key_, k, 1, empty);
    return empty;
  }

 private:
  EnsembleKey key_;
  Mode mode_;
  std::string dir_;
};

/// Which realizations one process runs: k with k mod ranks == rank (one process: all).
/// Round robin rather than blocks, so a rank that is given the last few indices of an
/// ensemble grown from n to m realizations does not run them alone.
struct Share {
  std::size_t rank = 0, ranks = 1;
  bool owns(std::size_t k) const { return k % ranks == rank; }
};

/// How many realizations a run of run_share poured and read back.
struct ShareCounts {
  std::size_t poured = 0, reused = 0;
};

/// This process's share of realizations 0 .. count-1, in increasing k: a realization in
/// `store` (when given) is read back, any other is run as f(k, realization_seed(seed, k)) on
/// opt.threads threads and, when `store` is given, written there the moment it finishes, so
/// a kill loses only the realizations in flight. `empty` is the result a load starts from
/// (e.g. PileEnsemble(config)). opt.progress counts the realizations poured.
template <class A, class F>
std::vector<std::pair<std::size_t, A>> run_share(std::size_t count, F&& f, const A& empty,
                                                 const RealizationStore* store, const EnsembleOptions& opt,
                                                 Share share = {}, ShareCounts* counts = nullptr) {
  require(share.ranks > 0 && share.rank < share.ranks, "run_share: rank ", share.rank, " of ", share.ranks);
  std::vector<std::size_t> to_pour, present;
  for (std::size_t k = 0; k < count; ++k) {
    if (!share.owns(k)) continue;
    (store && store->has(k) ? present : to_pour).push_back(k);
  }
  // run_ensemble seeds by its own index j; realization to_pour[j] takes the seed of its own
  // index, so a realization's bits do not depend on which others are still missing.
  auto poured = run_ensemble(
      to_pour.size(),
      [&](std::size_t j, std::uint64_t) {
        const std::size_t k = to_pour[j];
        A a = f(k, realization_seed(opt.seed, k));
        if (store) store->save(k, a);
        return a;
      },
      opt);
  if (counts) *counts = {to_pour.size(), present.size()};
  std::vector<std::pair<std::size_t, A>> out;
  out.reserve(to_pour.size() + present.size());
  std::size_t i = 0, j = 0;
  while (i < to_pour.size() || j < present.size()) {
    if (j == present.size() || (i < to_pour.size() && to_pour[i] < present[j])) {
      out.emplace_back(to_pour[i], std::move(poured[i]));
      ++i;
    } else {
      out.emplace_back(present[j], store->load(present[j], empty));
      ++j;
    }
  }
  return out;
}

/// Realizations 0 .. count-1 of an ensemble, merged in realization order into a copy of
/// `empty`: those in `store` are read, the others poured (and written). The same bits as
/// run_ensemble followed by an in-order merge, whatever was on disk.
template <class A, class F>
A run_stored_ensemble(std::size_t count, F&& f, const A& empty, const RealizationStore* store,
                      const EnsembleOptions& opt = {}, ShareCounts* counts = nullptr) {
  auto parts = run_share(count, f, empty, store, opt, Share{}, counts);
  A all = empty;
  for (auto& [k, a] : parts) all.merge(a);
  return all;
}

/// The merge command: realizations 0 .. count-1 of `store`, read and merged in order into
/// a copy of `empty`; nothing is poured. Refuses an ensemble with realizations missing,
/// naming the first few.
template <class A>
A merge_stored(const RealizationStore& store, std::size_t count, const A& empty) {
  const auto m = store.missing(count);
  if (!m.empty()) {
    std::ostringstream s;
    for (std::size_t i = 0; i < std::min<std::size_t>(m.size(), 5); ++i) s << (i ? ", " : "") << m[i];
    if (m.size() > 5) s << ", ...";
    fail("merge_stored: ", m.size(), " of ", count, " realizations of ", store.key().folder(),
         " are not in '", store.folder(), "' (", s.str(), "); run the ensemble to pour them");
  }
  A all = empty;
  for (std::size_t k = 0; k < count; ++k) all.merge(store.load(k, empty));
  return all;
}

}  // namespace grainline::deposition
