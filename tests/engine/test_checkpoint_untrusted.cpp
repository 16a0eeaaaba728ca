// Checkpoints read as untrusted input: a file whose checksum matches (recomputed after an
// edit, as a crafted file would have it) is still checked field by field, and every
// impossible value is refused with a message naming it, before anything is used.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>

#include "../support/errors.hpp"
#include "../support/scenes.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
std::string tmp(const std::string& name) { return std::string(GRAINLINE_TEST_TMP_DIR) + "/" + name; }

constexpr const char* k_magic = "GRAINLINE-CHECKPOINT";

// Rewrites a checkpoint's payload with `edit` and puts a matching checksum on it.
void rewrite_payload(const std::string& path, const std::function<void(std::vector<unsigned char>&)>& edit) {
  std::ifstream is(path, std::ios::binary);
  std::vector<unsigned char> all((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
  is.close();
  const std::size_t head = std::strlen(k_magic) + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  std::vector<unsigned char> payload(all.begin() + static_cast<long>(head), all.end() - 8);
  edit(payload);
  const std::uint64_t n = payload.size(), h = io::fnv1a64(payload.data(), payload.size());
  std::vector<unsigned char> out(all.begin(), all.begin() + static_cast<long>(head));
  std::memcpy(out.data() + std::strlen(k_magic) + sizeof(std::uint32_t), &n, sizeof n);
  out.insert(out.end(), payload.begin(), payload.end());
  out.insert(out.end(), reinterpret_cast<const unsigned char*>(&h), reinterpret_cast<const unsigned char*>(&h) + 8);
  std::ofstream os(path, std::ios::binary | std::ios::trunc);
  os.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
}

// Two grains resting on each other on a floor in 2D: one pair in the list, one history.
Simulation<2> two_grains() {
  const auto p = ContactParams::paper_default();
  Simulation<2> sim(HookeHistory(p), 5e-6);
  sim.add_wall(PlaneWall<2>::floor(0.0, p));
  sim.add_particle(Vec2(0, 0.005), 0.005);
  sim.add_particle(Vec2(0.001, 0.0151), 0.005);  // 0.15 mm above the first: a listed pair
  sim.run(200);
  REQUIRE(sim.pair_list_size() == 1);
  return sim;
}

// The refusal of a file that was saved from a simulation edited into an impossible state.
std::string refusal_after(const std::function<void(ParticleSet<2>&)>& edit, const std::string& name) {
  auto sim = two_grains();
  edit(sim.particles_mut());
  const auto path = tmp(name);
  sim.save_checkpoint(path);
  return test::error_of([&] { (void)Simulation<2>::load_checkpoint(path); });
}
}  // namespace

TEST_CASE("checkpoint (untrusted): impossible particle values are refused by name") {
  // Each file has a valid checksum: only the field checks can catch these.
  CHECK(refusal_after([](auto& p) { p.radius[1] = -0.005; }, "neg_radius.ckpt").find("radius") != std::string::npos);
  CHECK(refusal_after([](auto& p) { p.mass[1] = 0; }, "zero_mass.ckpt").find("mass") != std::string::npos);
  CHECK(refusal_after([](auto& p) { p.inv_mass[1] = -1; }, "neg_inv_mass.ckpt").find("inverse mass") !=
        std::string::npos);
  CHECK(refusal_after([](auto& p) { p.role[1] = static_cast<Role>(7); }, "role.ckpt").find("invalid role") !=
        std::string::npos);
  CHECK(refusal_after([](auto& p) { p.id[1] = p.id[0]; }, "dup_id.ckpt").find("id that is repeated") !=
        std::string::npos);
  CHECK(refusal_after([](auto& p) { p.v[0][0] = std::numeric_limits<double>::quiet_NaN(); }, "nan_v.ckpt")
            .find("non-finite") != std::string::npos);
}

TEST_CASE("checkpoint (untrusted): a pair index or image code out of range is refused, not followed") {
  // The payload ends with: pair rows, partners, images, histories, one wall history
  // vector, the extra block (u64 size, no bytes). Offsets counted from the end:
  //   extra size 8 | wall histories 8 + 2*16 | histories 8 + 16 | images 8 | partner 4 | count 8
  auto sim = two_grains();
  const auto path = tmp("partner.ckpt");
  sim.save_checkpoint(path);
  const std::size_t from_end_partner = 8 + (8 + 2 * 16) + (8 + 16) + 8 + 4;
  rewrite_payload(path, [&](std::vector<unsigned char>& b) {
    std::uint32_t j;
    std::memcpy(&j, b.data() + b.size() - from_end_partner, 4);
    REQUIRE(j == 1u);  // the layout is as counted above
    j = 1000000;       // far outside the two particles
    std::memcpy(b.data() + b.size() - from_end_partner, &j, 4);
  });
  CHECK(test::error_of([&] { (void)Simulation<2>::load_checkpoint(path); }).find("partner out of range") !=
        std::string::npos);

  // A periodic scene has one image code per pair; code 200 would index past the 9 shifts.
  const auto p = ContactParams::paper_default();
  SimulationOptions<2> o;
  o.domain.lo = Vec2(0, 0);
  o.domain.hi = Vec2(0.1, 1);
  o.domain.set(0, Bound::periodic);
  Simulation<2> per(HookeHistory(p), 5e-6, o);
  per.add_wall(PlaneWall<2>::floor(0.0, p));
  per.add_particle(Vec2(0.0052, 0.005), 0.005);
  per.add_particle(Vec2(0.0948, 0.005), 0.005);  // a neighbour of the first through the boundary
  per.run(10);
  REQUIRE(per.pair_list_size() == 1);
  const auto ppath = tmp("image.ckpt");
  per.save_checkpoint(ppath);
  const std::size_t from_end_image = 8 + (8 + 2 * 16) + (8 + 16) + 1;
  rewrite_payload(ppath, [&](std::vector<unsigned char>& b) { b[b.size() - from_end_image] = 200; });
  CHECK(test::error_of([&] { (void)Simulation<2>::load_checkpoint(ppath); }).find("image code") !=
        std::string::npos);
}

TEST_CASE("checkpoint (untrusted): a stateless law's counts cannot make the loader allocate without bound") {
  // A frictionless law stores no bytes per history, only counts: a count of 2^60 would
  // pass any "bytes left" bound. It must match the particles instead.
  const auto p = ContactParams::paper_default();
  Simulation<2, HookeFrictionless> sim(HookeFrictionless(p), 5e-6);
  sim.add_wall(PlaneWall<2>::floor(0.0, p));
  sim.add_particle(Vec2(0, 0.005), 0.005);
  sim.run(10);
  const auto path = tmp("stateless.ckpt");
  sim.save_checkpoint(path);
  // End: wall history count (8) then the extra size (8).
  rewrite_payload(path, [](std::vector<unsigned char>& b) {
    const std::uint64_t huge = 1ull << 60;
    std::memcpy(b.data() + b.size() - 16, &huge, 8);
  });
  CHECK(test::error_of([&] { (void)Simulation<2, HookeFrictionless>::load_checkpoint(path); })
            .find("contact states") != std::string::npos);
}

TEST_CASE("checkpoint (untrusted): an extra block size is checked against the file before it is allocated") {
  // The size is the payload's last 8 bytes here (no extra block). 2^29 was allocated
  // (512 MB) before the file was found to end early (found by fuzz_checkpoint: 1 GB per
  // input; tests/fuzz/corpus/checkpoint/regress-extra-block-1gb).
  auto sim = two_grains();
  const auto path = tmp("extra_size.ckpt");
  sim.save_checkpoint(path);
  rewrite_payload(path, [](std::vector<unsigned char>& b) {
    std::uint64_t n;
    std::memcpy(&n, b.data() + b.size() - 8, 8);
    REQUIRE(n == 0u);
    n = 1ull << 29;
    std::memcpy(b.data() + b.size() - 8, &n, 8);
  });
  CHECK(test::error_of([&] { (void)Simulation<2>::load_checkpoint(path); }).find("extra block of 536870912 bytes") !=
        std::string::npos);
}

TEST_CASE("checkpoint: a save never leaves a temporary file, and two saves to one path do not collide") {
  auto sim = two_grains();
  const auto path = tmp("twice.ckpt");
  sim.save_checkpoint(path);
  sim.save_checkpoint(path);
  (void)Simulation<2>::load_checkpoint(path);
  const auto dir = std::filesystem::path(path).parent_path();
  for (const auto& e : std::filesystem::directory_iterator(dir))
    CHECK(e.path().filename().string().find("twice.ckpt.partial") == std::string::npos);
}

TEST_CASE("checkpoint (untrusted): fewer pair rows than particles only with a rebuild pending") {
  // Saved between an insertion and the next step, a file holds rows for the particles of
  // the last rebuild only (two here, of three particles): valid, because the next step
  // rebuilds. The same file with the pending rebuild cleared is refused: the third
  // particle would never be listed. Offsets from the end of the payload:
  //   extra size 8 | wall histories 8 + 3*16 | histories 8 + 16 | images 8 | partners 8 + 4
  //   | rows 8 + 3*4 | sleep: asleep 8 + 3, moving 8 + 3, quiet 8 + 3*4, frozen_ok 8 + 1,
  //   frozen_f 8, frozen_t 8 | sleep options 1 + 3*8 | extra reaches 8 + 2*8
  //   | rebuild positions 8 + 2*16 | rebuilds since sort 4 | forces current 1 | rebuild pending 1
  auto sim = two_grains();
  sim.add_particle(Vec2(0.02, 0.03), 0.005);  // no row until the next step
  const auto path = tmp("pending.ckpt");
  sim.save_checkpoint(path);
  CHECK_NOTHROW((void)Simulation<2>::load_checkpoint(path));
  const std::size_t from_end_xbuild = 8 + (8 + 3 * 16) + (8 + 16) + 8 + (8 + 4) + (8 + 3 * 4) +
                                      (11 + 11 + 20 + 9 + 8 + 8) + 25 + (8 + 2 * 8) + (8 + 2 * 16);
  const std::size_t from_end_pending = from_end_xbuild + 4 + 1 + 1;
  rewrite_payload(path, [&](std::vector<unsigned char>& b) {
    std::uint64_t count;
    std::memcpy(&count, b.data() + b.size() - from_end_xbuild, 8);
    REQUIRE(count == 2u);                             // two rebuild positions: the layout is as counted
    REQUIRE(b[b.size() - from_end_pending] == 1);     // the rebuild is pending
    REQUIRE(b[b.size() - from_end_pending - 1] == 1);  // (after the list's built flag)
    b[b.size() - from_end_pending] = 0;
  });
  CHECK(test::error_of([&] { (void)Simulation<2>::load_checkpoint(path); }).find("no rebuild is pending") !=
        std::string::npos);
}

TEST_CASE("checkpoint (untrusted): an extra reach the search cannot hold is refused") {
  // The list was made with each grain's extra reach (free flight); one above r_max + skin/2
  // would make the clearances count a pair as listed that the search never listed. Same
  // file and layout as the test above; the extra reaches follow the rebuild positions.
  auto sim = two_grains();
  sim.add_particle(Vec2(0.02, 0.03), 0.005);
  const auto path = tmp("extra.ckpt");
  sim.save_checkpoint(path);
  const std::size_t from_end_extra = 8 + (8 + 3 * 16) + (8 + 16) + 8 + (8 + 4) + (8 + 3 * 4) +
                                     (11 + 11 + 20 + 9 + 8 + 8) + 25 + (8 + 2 * 8);
  for (const double bad : {0.1, -1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    sim.save_checkpoint(path);
    rewrite_payload(path, [&](std::vector<unsigned char>& b) {
      std::uint64_t count;
      std::memcpy(&count, b.data() + b.size() - from_end_extra, 8);
      REQUIRE(count == 2u);  // one reach per listed row: the layout is as counted
      std::memcpy(b.data() + b.size() - from_end_extra + 8, &bad, 8);
    });
    CHECK(test::error_of([&] { (void)Simulation<2>::load_checkpoint(path); }).find("extra reach of") !=
          std::string::npos);
  }
}

TEST_CASE("checkpoint (untrusted): the contact store refuses more rows than particles, or a partner without a row") {
  using Store = engine::ContactStore<2, HookeHistory>;
  auto load = [](const neighbor::PairRows& pr, std::size_t particles) {
    Store s;
    s.pairs = pr;
    s.history.resize(pr.partner.size());
    io::BinaryWriter w;
    s.save(w);
    auto r = io::BinaryReader::from_bytes(w.bytes(), "store");
    Store t;
    return test::error_of([&] { t.load(r, particles, true, "store"); });
  };
  neighbor::PairRows pr;
  pr.row = {0, 1, 1};  // two rows, particle 0 touching particle 1
  pr.partner = {1};
  CHECK(load(pr, 2).empty());
  CHECK(load(pr, 5).empty());  // three particles added since the rebuild
  CHECK(load(pr, 1).find("rows do not match") != std::string::npos);
  pr.row.clear();
  CHECK(load(pr, 2).find("rows do not match") != std::string::npos);
  pr.row = {0, 1, 1};
  pr.partner = {3};  // a particle that exists but had no row at the rebuild
  CHECK(load(pr, 5).find("partner out of range") != std::string::npos);
  // Rows that end at the partner count but are not monotone: the first row's range
  // {0, 5} would read past the (empty) partners (found by fuzz_checkpoint; the input is
  // tests/fuzz/corpus/checkpoint/regress-rows-not-monotone).
  pr.row = {0, 5, 0};
  pr.partner.clear();
  CHECK(load(pr, 2).find("not monotone") != std::string::npos);
}
