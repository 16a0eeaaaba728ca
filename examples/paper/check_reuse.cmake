# Test of the paper driver's reuse of a poured ensemble (run by ctest, see CMakeLists.txt):
# an ensemble is reused only for the same grains, ensemble size and seed, and one poured
# from another source height goes to its own folder, and a larger ensemble pours only the
# realizations it lacks. Tiny piles (150 grains x 2), ~2 s each.
# usage: cmake -DPAPER=<driver> -DOUT=<scratch folder> -P check_reuse.cmake
file(REMOVE_RECURSE "${OUT}")
function(pour expect_reuse)
  list(JOIN ARGN " " args)
  execute_process(COMMAND "${PAPER}" fig2 --case pile2d_narrow --particles 150 --realizations 2 --threads 1
                          --out "${OUT}" ${ARGN}
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "paper fig2 ${args} failed (${rc}):\n${out}\n${err}")
  endif()
  string(FIND "${out}" "reusing" at)
  if(expect_reuse AND at EQUAL -1)
    message(FATAL_ERROR "paper fig2 ${args}: expected the ensemble to be reused:\n${out}")
  elseif(NOT expect_reuse AND NOT at EQUAL -1)
    message(FATAL_ERROR "paper fig2 ${args}: reused an ensemble that differs:\n${out}")
  endif()
endfunction()
pour(FALSE --seed 1)
pour(TRUE --seed 1)                    # same size and seed: reused
pour(FALSE --seed 2)                   # another seed: poured again
pour(FALSE --seed 2 --source-bottom 20)  # another height: its own folder
foreach(f pile2d_narrow/summary.csv pile2d_narrow_bottom20/summary.csv)
  if(NOT EXISTS "${OUT}/${f}")
    message(FATAL_ERROR "missing ${OUT}/${f}")
  endif()
endforeach()
file(STRINGS "${OUT}/pile2d_narrow/summary.csv" seed REGEX "^seed,")
if(NOT seed STREQUAL "seed,2")
  message(FATAL_ERROR "pile2d_narrow/summary.csv: expected seed,2, found '${seed}'")
endif()
file(STRINGS "${OUT}/pile2d_narrow_bottom20/summary.csv" bottom REGEX "^source_bottom_dp,")
if(NOT bottom STREQUAL "source_bottom_dp,20")
  message(FATAL_ERROR "pile2d_narrow_bottom20/summary.csv: expected source_bottom_dp,20, found '${bottom}'")
endif()
# Below the whole-case reuse, each realization is kept: a larger ensemble of the same case
# pours only the new realizations and reads the others from the case's store.
execute_process(COMMAND "${PAPER}" fig2 --case pile2d_narrow --particles 150 --realizations 3 --threads 1
                        --out "${OUT}" --seed 2
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT out MATCHES "pile2d_narrow: 1 realizations poured, 2 read from")
  message(FATAL_ERROR "paper fig2 --realizations 3 --seed 2: expected 1 poured and 2 read (${rc}):\n${out}\n${err}")
endif()
file(STRINGS "${OUT}/pile2d_narrow/summary.csv" n REGEX "^realizations,")
if(NOT n STREQUAL "realizations,3")
  message(FATAL_ERROR "pile2d_narrow/summary.csv: expected realizations,3, found '${n}'")
endif()
