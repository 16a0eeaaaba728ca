#pragma once
// The inserter a scene pours with, chosen at run time: LAMMPS fix pour's protocol (the
// default: the paper poured with LAMMPS) or our batch protocol (a batch fills the region
// to the target fraction once the previous one has left it). docs/deposition.md compares them.
#include <cstdint>
#include <string>
#include <variant>

#include "grainline/core/error.hpp"
#include "grainline/deposition/fix_pour.hpp"
#include "grainline/deposition/inserter.hpp"
#include "grainline/io/binary.hpp"

namespace grainline::deposition {

enum class InserterKind {
  pour,   // FixPourInserter: LAMMPS fix pour (nper from the largest grain, every nfreq steps)
  batch,  // BatchInserter: fill to the fraction, next batch when the region is clear
};

inline const char* to_string(InserterKind k) { return k == InserterKind::pour ? "pour" : "batch"; }

inline InserterKind parse_inserter(const std::string& s) {
  if (s == "pour") return InserterKind::pour;
  if (s == "batch") return InserterKind::batch;
  fail("unknown inserter '", s, "': use 'pour' (LAMMPS fix pour, the default) or 'batch' (fill the region, "
       "next batch once it is clear)");
}

template <int D, class Region>
class SceneInserter {
 public:
  using Pour = FixPourInserter<D, Region>;
  using Batch = BatchInserter<D, Region>;

  explicit SceneInserter(Pour p) : v_(std::move(p)) {}
  explicit SceneInserter(Batch b) : v_(std::move(b)) {}

  InserterKind kind() const { return std::holds_alternative<Pour>(v_) ? InserterKind::pour : InserterKind::batch; }
  Pour& pour() { return get<Pour>("pour"); }
  const Pour& pour() const { return get<Pour>("pour"); }
  Batch& batch() { return get<Batch>("batch"); }
  const Batch& batch() const { return get<Batch>("batch"); }

  std::uint64_t total() const { return visit([](const auto& i) { return i.config().total; }); }
  const Region& region() const { return visit([](const auto& i) -> const Region& { return i.config().region; }); }
  std::uint64_t inserted() const { return visit([](const auto& i) { return i.inserted(); }); }
  std::uint64_t batches() const { return visit([](const auto& i) { return i.batches(); }); }
  std::uint64_t short_batches() const { return visit([](const auto& i) { return i.short_batches(); }); }
  bool done() const { return visit([](const auto& i) { return i.done(); }); }

  template <class Sim>
  std::size_t maybe_insert(Sim& sim) {
    return std::visit([&](auto& i) { return i.maybe_insert(sim); }, v_);
  }
  /// 0 for the batch inserter (it waits on the region, not on a period).
  template <class Sim>
  std::uint64_t steps_to_next_insertion(const Sim& sim) const {
    if (const Pour* p = std::get_if<Pour>(&v_)) return p->steps_to_next_insertion(sim);
    return 0;
  }

  // The kind goes first, so a checkpoint of one inserter is not read as the other's.
  void save(io::BinaryWriter& w) const {
    w.put(static_cast<std::uint64_t>(kind()));
    visit([&](const auto& i) { i.save(w); });
  }
  void load(io::BinaryReader& r) {
    const auto k = r.get<std::uint64_t>();
    require(k == static_cast<std::uint64_t>(kind()), "pour checkpoint was written with the '",
            to_string(static_cast<InserterKind>(k)), "' inserter, this scene uses '", to_string(kind()),
            "': configure the scene's inserter as the saved one was");
    std::visit([&](auto& i) { i.load(r); }, v_);
  }

 private:
  template <class F>
  decltype(auto) visit(F&& f) const { return std::visit(std::forward<F>(f), v_); }
  template <class T>
  T& get(const char* name) {
    require(std::holds_alternative<T>(v_), "this scene pours with the '", to_string(kind()), "' inserter, not '", name, "'");
    return std::get<T>(v_);
  }
  template <class T>
  const T& get(const char* name) const {
    require(std::holds_alternative<T>(v_), "this scene pours with the '", to_string(kind()), "' inserter, not '", name, "'");
    return std::get<T>(v_);
  }
  std::variant<Pour, Batch> v_;
};

}  // namespace grainline::deposition
