#pragma once
// Snapshots every Delta t of simulated time (default 0.25 s, paper Supp. Note 4) for the
// time evolution: displacement fields S and layering. Two ways to use it:
//  - keep every snapshot (small runs, later analysis), or
//  - stream: keep only the previous snapshot and hand each consecutive pair (and the
//    packing at the newer time) to a callback that bins what it needs; memory stays at
//    one snapshot however long the run.
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/analysis/displacement.hpp"
#include "grainline/core/error.hpp"

namespace grainline::observers {

template <int D>
class SnapshotRecorder {
 public:
  using Snapshot = analysis::Snapshot<D>;
  /// Called with (before, after, packing at 'after'); the packing includes contacts.
  using PairCallback = std::function<void(const Snapshot&, const Snapshot&, const analysis::ContactNetwork<D>&)>;

  explicit SnapshotRecorder(double interval = 0.25, bool keep_all = false) : interval_(interval), keep_(keep_all) {
    require(std::isfinite(interval) && interval > 0, "snapshot interval ", interval, " s must be > 0");
  }

  void on_pair(PairCallback f) { on_pair_ = std::move(f); }

  /// Registers with a simulation: one snapshot now and then every interval (rounded to
  /// whole steps; the actual interval is interval_steps() * dt).
  template <class Sim>
  void attach(Sim& sim) {
    steps_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(interval_ / sim.dt())));
    take(sim);
    sim.add_observer(steps_, [this](const Sim& s) { take(s); });
  }

  std::uint64_t interval_steps() const { return steps_; }
  std::size_t count() const { return taken_; }
  const std::vector<Snapshot>& snapshots() const { return all_; }
  const Snapshot& last() const { return last_; }

 private:
  template <class Sim>
  void take(const Sim& sim) {
    auto net = sim.network();
    Snapshot s = Snapshot::of(net, sim.time());
    if (taken_ > 0 && on_pair_) on_pair_(last_, s, net);
    if (keep_) all_.push_back(s);
    last_ = std::move(s);
    ++taken_;
  }

  double interval_;
  bool keep_;
  std::uint64_t steps_ = 1;
  std::size_t taken_ = 0;
  Snapshot last_;
  std::vector<Snapshot> all_;
  PairCallback on_pair_;
};

}  // namespace grainline::observers
