# ctest of the ensemble runners (registered in CMakeLists.txt), on tiny piles (4 x 120 grains):
#   MODE=ranks  : quickstart under `mpirun -np 2` merges to the same bits as one process
#                 (ensemble.grle compared byte for byte: every field sum, profile, shape).
#   MODE=resume : a run killed after 2 of 4 piles, then one with piles 1 and 2 lost in
#                 flight (one only as a half-written temporary), are completed by a rerun
#                 that pours only what is missing (under mpirun when MPIRUN is given), and
#                 give the bits of one uninterrupted run.
# usage: cmake -DQUICKSTART=<exe> -DOUT=<scratch> -DMODE=ranks|resume [-DMPIRUN=<mpirun>] -P check_ensemble_runs.cmake
file(REMOVE_RECURSE "${OUT}")
set(ENV{OMPI_ALLOW_RUN_AS_ROOT} 1)  # CI containers run as root; mpirun refuses it otherwise
set(ENV{OMPI_ALLOW_RUN_AS_ROOT_CONFIRM} 1)
set(common --particles 120 --threads 1 --seed 3)
function(run name expect)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  list(JOIN ARGN " " cmd)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name}: `${cmd}` failed (${rc}):\n${out}\n${err}")
  endif()
  if(NOT out MATCHES "${expect}")
    message(FATAL_ERROR "${name}: expected output matching '${expect}':\n${out}")
  endif()
  message(STATUS "${name}: ${out}")
endfunction()
function(same a b what)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${a}" "${b}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what}: ${a} and ${b} differ")
  endif()
endfunction()

run(serial "4 piles of 120 grains" ${QUICKSTART} ${common} --realizations 4 --out ${OUT}/serial)
if(MODE STREQUAL "ranks")
  run(ranks "over 2 ranks: 4 poured" ${MPIRUN} -np 2 --oversubscribe ${QUICKSTART} ${common} --realizations 4
      --out ${OUT}/ranks)
  same(${OUT}/serial/ensemble.grle ${OUT}/ranks/ensemble.grle "2 ranks against 1 process")
  # The check has teeth: another seed family gives other bits.
  run(other "4 piles" ${QUICKSTART} --particles 120 --threads 1 --seed 4 --realizations 4 --out ${OUT}/other)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/serial/ensemble.grle ${OUT}/other/ensemble.grle
                  RESULT_VARIABLE rc)
  if(rc EQUAL 0)
    message(FATAL_ERROR "seeds 3 and 4 gave the same ensemble: the comparison cannot fail")
  endif()
elseif(MODE STREQUAL "resume")
  set(store ${OUT}/store)
  set(rerun ${QUICKSTART})
  if(MPIRUN)
    set(rerun ${MPIRUN} -np 2 --oversubscribe ${QUICKSTART})
  endif()
  run(first_two "2 poured, 0 read" ${QUICKSTART} ${common} --realizations 2 --store ${store} --out ${OUT}/a)
  run(rest "2 poured, 2 read" ${rerun} ${common} --realizations 4 --store ${store} --out ${OUT}/b)
  same(${OUT}/serial/ensemble.grle ${OUT}/b/ensemble.grle "run of 2, then of 4, against one run of 4")
  file(GLOB dirs LIST_DIRECTORIES true ${store}/*)
  list(LENGTH dirs n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "expected one ensemble folder under ${store}, found: ${dirs}")
  endif()
  file(REMOVE ${dirs}/r000001.grle ${dirs}/r000002.grle)
  file(WRITE ${dirs}/r000002.grle.partial.12345.0 "killed while writing")
  run(lost_in_flight "2 poured, 2 read" ${rerun} ${common} --realizations 4 --store ${store} --out ${OUT}/c)
  same(${OUT}/serial/ensemble.grle ${OUT}/c/ensemble.grle "rerun after a kill against one run of 4")
  run(merge_only "0 poured, 4 read" ${QUICKSTART} ${common} --realizations 4 --store ${store} --out ${OUT}/d)
  same(${OUT}/serial/ensemble.grle ${OUT}/d/ensemble.grle "merge of the stored piles against one run of 4")
else()
  message(FATAL_ERROR "MODE must be ranks or resume, not '${MODE}'")
endif()
