// PileEnsemble before any realization: its base stress profiles do not exist yet, and
// asking for them is refused with a reason (quickstart --realizations 0 used to
// dereference the empty optional: SIGSEGV).
#include <doctest/doctest.h>

#include "grainline/analysis/pile_ensemble.hpp"

using namespace grainline;

TEST_CASE("pile ensemble: base stress profiles before the first realization are refused (not dereferenced)") {
  analysis::PileEnsemble<2> e(analysis::PileEnsembleConfig<2>{});
  CHECK(e.realizations() == 0);
  CHECK_THROWS_WITH_AS(e.base_stress_dem(), doctest::Contains("no realization added yet"), grainline::Error);
  CHECK_THROWS_WITH_AS(e.base_stress_rw(), doctest::Contains("no realization added yet"), grainline::Error);
}
