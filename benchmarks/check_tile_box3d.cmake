# benchmarks/lammps/tile_box3d.py (the data files LAMMPS times in the N sweep) makes the
# same boxes as `bench_throughput --tile` (what grainline times): an 80-sphere box (5 x 4 x 4,
# not square, so the x and y offsets differ) dropped for 30 000 steps (landed, in contact)
# and dumped, then tiled 2 x 2 both ways and run 100 steps. Both runs must report the same
# particle count, contact count and position checksum to the last digit: the file keeps
# every value (%.17g round-trips, the diameter halves exactly) and the copies' order.
# Tried: the copies' order swapped, the y offset taken from x, or a spin column lost each
# make it fail. ~1 s.
#   cmake -DBENCH=... -DPYTHON=... -DSRC=<source root> -DOUT=... -P check_tile_box3d.cmake
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")

function(run var)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE o ERROR_VARIABLE e RESULT_VARIABLE rc TIMEOUT 60)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN}: status ${rc}\n${o}\n${e}")
  endif()
  set(${var} "${o}" PARENT_SCOPE)
endfunction()

# bench_throughput's result line: code,scene,neighbor,particles,steps,seconds,rate,rebuilds,
# contacts,ke,tile,x_checksum; keeps particles, contacts and the checksum.
function(essentials line var)
  string(STRIP "${line}" line)
  string(REPLACE "," ";" f "${line}")
  list(GET f 3 n)
  list(GET f 8 c)
  list(GET f 11 x)
  set(${var} "particles ${n}, contacts ${c}, x checksum ${x}" PARENT_SCOPE)
endfunction()

run(o ${PYTHON} ${SRC}/benchmarks/lammps/make_box3d.py ${OUT}/box.data 5 4 4 12345)
run(o ${BENCH} --scene box3d --input ${OUT}/box.data --steps 30000 --write-dump ${OUT}/box.dump)
run(o ${PYTHON} ${SRC}/benchmarks/lammps/tile_box3d.py ${OUT}/box.dump 2 ${OUT}/box_t2.data)
run(tiled ${BENCH} --scene box3d --input ${OUT}/box.dump --tile 2 --steps 100)
run(file ${BENCH} --scene box3d --input ${OUT}/box_t2.data --steps 100)
essentials("${tiled}" a)
essentials("${file}" b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "tile_box3d.py and --tile give different boxes:\n  --tile 2:      ${a}\n  tile_box3d.py: ${b}")
endif()
if(NOT a MATCHES "particles 320, contacts [1-9]")
  message(FATAL_ERROR "expected 4 copies of 80 spheres in contact: ${a}")
endif()
message(STATUS "the same box both ways: ${a}")
