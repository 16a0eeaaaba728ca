// Ensembles that survive a kill and grow across runs (deposition/realization_store.hpp):
// results saved as named records come back bit for bit; a rerun pours only what is
// missing and merges to the same bits as one uninterrupted run; files of another ensemble,
// missing records and missing realizations are refused with a message naming them.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "grainline/analysis/silo_ensemble.hpp"
#include "grainline/deposition/realization_store.hpp"
#include "grainline/grainline.hpp"

using namespace grainline;

namespace {

std::string scratch(const std::string& name) {
  const std::string p = std::string(GRAINLINE_TEST_TMP_DIR) + "/" + name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

// A cheap stand-in for a pile: a field and a profile filled from the realization's seed,
// with sums whose bits depend on the order of merging (so an out-of-order merge shows).
struct Toy {
  using F = analysis::VectorField<analysis::Cartesian<2>>;
  F field{analysis::Grid<2>::covering(Vec2(0, 0), Vec2(1, 1), Vec2(0.1, 0.1))};
  analysis::EnsembleProfile profile{std::vector<double>{0.1, 0.2, 0.3}};
  std::vector<std::uint64_t> seeds;  // which realizations it holds, in merge order
  void merge(const Toy& o) {
    field.merge(o.field);
    profile.merge(o.profile);
    seeds.insert(seeds.end(), o.seeds.begin(), o.seeds.end());
  }
  template <class Ar>
  void archive(Ar& ar) {
    ar.nested("field", field);
    ar.nested("profile", profile);
    ar("seeds", seeds);
  }
};

Toy make_toy(std::uint64_t seed) {
  Toy t;
  Rng rng(seed);
  for (int i = 0; i < 40; ++i)
    t.field.add(Vec2(rng.uniform(), rng.uniform()), Vec2(rng.normal() / 3, rng.uniform() * 1e-3));
  t.field.end_realization();
  t.profile.add(std::vector<double>{rng.uniform(), rng.normal(), 1e6 * rng.uniform()});
  t.seeds.push_back(seed);
  return t;
}

// A result of another kind than Toy.
struct Other {
  double x = 0;
  template <class Ar>
  void archive(Ar& ar) {
    ar("x", x);
  }
};

template <class A>
std::vector<unsigned char> bits(const A& a) {
  return io::archive_bytes(a);
}

}  // namespace

TEST_CASE("realization store: a rerun pours only the missing realizations and merges to the bits of one uninterrupted run") {
  const std::size_t n = 7;
  deposition::EnsembleOptions eo;
  eo.seed = 42;
  eo.threads = 3;
  std::atomic<int> calls{0};
  std::set<std::size_t> poured;
  std::mutex m;
  auto f = [&](std::size_t k, std::uint64_t s) {
    ++calls;
    std::lock_guard<std::mutex> lock(m);
    poured.insert(k);
    return make_toy(s);
  };
  const Toy empty;
  // The reference: one run, no store, merged in realization order.
  Toy reference = empty;
  for (auto& t : deposition::run_ensemble(n, f, eo)) reference.merge(t);
  // The bits do depend on the merge order (else the comparisons below could not fail).
  Toy reversed = empty;
  {
    auto all = deposition::run_ensemble(n, f, eo);
    for (std::size_t k = n; k-- > 0;) reversed.merge(all[k]);
  }
  CHECK(bits(reversed) != bits(reference));

  const deposition::RealizationStore store(scratch("store_resume"), {"toy", "uniform", 40, 42});
  calls = 0;
  deposition::ShareCounts counts;
  // "Killed" after 3 of 7: a run of the first 3.
  const Toy three = deposition::run_stored_ensemble(3, f, empty, &store, eo, &counts);
  CHECK(counts.poured == 3);
  CHECK(three.field.realizations() == 3);
  // The rerun pours the other 4 and reads the first 3.
  calls = 0;
  poured.clear();
  const Toy all = deposition::run_stored_ensemble(n, f, empty, &store, eo, &counts);
  CHECK(calls == 4);
  CHECK(counts.poured == 4);
  CHECK(counts.reused == 3);
  CHECK(poured == std::set<std::size_t>{3, 4, 5, 6});
  CHECK(bits(all) == bits(reference));

  // Killed with realizations 2 and 5 in flight: one never finished, one died mid-write
  // (only its temporary is there). The rerun pours those two, nothing else.
  std::filesystem::remove(store.path(2));
  std::filesystem::remove(store.path(5));
  std::ofstream(store.path(5) + ".partial.999.0") << "half a file";
  calls = 0;
  poured.clear();
  const Toy again = deposition::run_stored_ensemble(n, f, empty, &store, eo, &counts);
  CHECK(poured == std::set<std::size_t>{2, 5});
  CHECK(bits(again) == bits(reference));

  // Nothing missing: the merge command reads and merges without pouring.
  calls = 0;
  CHECK(bits(deposition::merge_stored(store, n, empty)) == bits(reference));
  CHECK(calls == 0);
}

TEST_CASE("realization store: ranks' shares (k mod N) cover the ensemble once and merge to the serial bits") {
  const std::size_t n = 9;
  deposition::EnsembleOptions eo;
  eo.seed = 7;
  eo.threads = 1;
  auto f = [](std::size_t, std::uint64_t s) { return make_toy(s); };
  const Toy empty;
  const Toy serial = deposition::run_stored_ensemble(n, f, empty, nullptr, eo);
  // Three "ranks" run their shares; "rank 0" merges all shares in realization order.
  std::vector<std::pair<std::size_t, Toy>> gathered;
  for (std::size_t r = 0; r < 3; ++r)
    for (auto& [k, t] : deposition::run_share(n, f, empty, nullptr, eo, {r, 3})) {
      CHECK(k % 3 == r);
      gathered.emplace_back(k, std::move(t));
    }
  std::sort(gathered.begin(), gathered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  REQUIRE(gathered.size() == n);
  Toy merged = empty;
  for (auto& [k, t] : gathered) {
    // What travels between ranks is the archive; merge what comes out of it.
    Toy received = empty;
    io::load_archive_bytes(received, io::archive_bytes(t), "realization " + std::to_string(k));
    merged.merge(received);
  }
  CHECK(bits(merged) == bits(serial));
}

TEST_CASE("realization store: another ensemble's file, a missing realization and a missing record are refused by name") {
  const std::string root = scratch("store_refusals");
  const deposition::RealizationStore a(root, {"toy", "uniform", 40, 1});
  const deposition::RealizationStore b(root, {"toy", "uniform", 40, 2});
  CHECK(a.folder() != b.folder());
  a.save(0, make_toy(1));
  std::filesystem::copy_file(a.path(0), b.path(0));
  CHECK_THROWS_WITH_AS(b.load(0, Toy{}), doctest::Contains("belongs to ensemble toy-uniform-n40-seed1"), Error);
  // A file saved under another index (renamed by hand) is refused too.
  a.save(3, make_toy(4));
  std::filesystem::rename(a.path(3), a.path(1));
  CHECK_THROWS_WITH_AS(a.load(1, Toy{}), doctest::Contains("holds realizations 3 .. 4"), Error);
  std::filesystem::remove(a.path(1));
  CHECK_THROWS_WITH_AS(deposition::merge_stored(a, 3, Toy{}), doctest::Contains("2 of 3 realizations"), Error);
  CHECK_THROWS_WITH_AS(deposition::merge_stored(a, 3, Toy{}), doctest::Contains("(1, 2)"), Error);
  // A result of another kind: the record it lacks is named.
  Other other;
  CHECK_THROWS_WITH_AS(deposition::load_result(a.path(0), a.key(), 0, 1, other),
                       doctest::Contains("has no record 'result.x'"), Error);
  // A damaged file: the checksum says so before anything is used.
  {
    std::fstream io(a.path(0), std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(200);
    io.put('\x7f');
  }
  CHECK_THROWS_WITH_AS(a.load(0, Toy{}), doctest::Contains("corrupt"), Error);
  CHECK_THROWS_WITH_AS(deposition::RealizationStore(root, {"toy/../x", "uniform", 40, 1}),
                       doctest::Contains("not a plain folder name"), Error);
}

TEST_CASE("realization store: pile and silo ensembles come back from their files bit for bit, and merge like the originals") {
  auto pile = [](std::uint64_t seed) {
    deposition::PileConfig c;
    c.particles = 80;
    c.source = deposition::PileSource::narrow_b;
    c.seed = seed;
    auto dep = deposition::make_pile_2d(c);
    deposition::pour_and_settle(dep.sim, dep.inserter);
    return dep.sim.network();
  };
  analysis::PileEnsembleConfig<2> pc;
  pc.half_width = 0.3;
  pc.height = 0.1;
  analysis::PileEnsemble<2> one(pc), two(pc);
  one.add(pile(1));
  two.add(pile(2));
  const std::string dir = scratch("store_piles");
  const deposition::EnsembleKey key{"pile2d", "narrow_b", 80, 1};
  deposition::save_result(dir + "/one.grle", key, 0, 1, one);
  deposition::save_result(dir + "/two.grle", key, 1, 1, two);
  const analysis::PileEnsemble<2> empty(pc);
  analysis::PileEnsemble<2> one_back = empty, two_back = empty;
  deposition::load_result(dir + "/one.grle", key, 0, 1, one_back);
  deposition::load_result(dir + "/two.grle", key, 1, 1, two_back);
  CHECK(bits(one_back) == bits(one));
  CHECK(one_back.contact_field().count(one_back.contact_field().grid().locate(Vec2(0, pc.base_top + 0.5 * pc.d_p))) > 0);
  analysis::PileEnsemble<2> mem = empty, disk = empty;
  mem.merge(one);
  mem.merge(two);
  disk.merge(one_back);
  disk.merge(two_back);
  CHECK(disk.realizations() == 2);
  CHECK(bits(disk) == bits(mem));
  CHECK(disk.mean_shape().height == mem.mean_shape().height);
  CHECK(analysis::central_dip(disk.base_stress_dem()).dip == analysis::central_dip(mem.base_stress_dem()).dip);

  deposition::SiloConfig sc;
  sc.width = 6;
  sc.particles = 60;
  auto dep = deposition::make_silo_2d(sc);
  deposition::pour_and_settle(dep.sim, dep.inserter);
  analysis::SiloEnsembleConfig ec;
  ec.half_width = 0.05;
  ec.height = 0.3;
  analysis::SiloEnsemble<2> silo(ec);
  silo.add(dep.sim.network());
  deposition::save_result(dir + "/silo.grle", {"silo2d", "rough", 60, 1}, 0, 1, silo);
  analysis::SiloEnsemble<2> silo_back{analysis::SiloEnsembleConfig{}};  // the file carries the configuration
  deposition::load_result(dir + "/silo.grle", {"silo2d", "rough", 60, 1}, 0, 1, silo_back);
  CHECK(bits(silo_back) == bits(silo));
  CHECK(silo_back.mean_fill_height() == silo.mean_fill_height());
  CHECK(silo_back.config().height == ec.height);
}
