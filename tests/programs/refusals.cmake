# Program-level checks of issue 21: every bad command line refused before any work, with
# one line on stderr naming the option and the value, exit status 1, nothing written;
# --help answered with the usage and status 0. Each case is one CTest test
# programs/<program>/<case> (run_refusal.cmake runs it in a scratch folder); every refused
# run stops before pouring, in well under a second.
#
#   grainline_refusal(<program> <case> <exit status> <expected text> [ARGS...])
# The text is looked for in stderr, or in stdout for status 0 (--help). In ARGS, @OUT@ is
# a fresh path that must not exist afterwards, @FILE@ a regular file.
set(_refusal_script ${CMAKE_CURRENT_LIST_DIR}/run_refusal.cmake)
set(_refusal_scratch ${PROJECT_BINARY_DIR}/tests/programs)
function(grainline_refusal program name rc expect)
  if(NOT TARGET ${program})
    return()
  endif()
  if(NOT DEFINED empty_out_ok)
    set(empty_out_ok OFF)
  endif()
  list(JOIN ARGN "|" args)
  set(stream stderr)
  if(rc EQUAL 0)
    set(stream stdout)
  endif()
  add_test(NAME programs/${program}/${name}
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> "-DARGS=${args}" -DEXPECT_RC=${rc}
                   "-DEXPECT=${expect}" -DSTREAM=${stream} -DSCRATCH=${_refusal_scratch}/${program}_${name}
                   -DEMPTY_OUT_OK=${empty_out_ok} -P ${_refusal_script})
  set_tests_properties(programs/${program}/${name} PROPERTIES TIMEOUT 30)
endfunction()

# --help: the usage and status 0, on every program.
foreach(p hello pile_2d pile_3d silo_2d silo_3d quickstart paper confirmatory)
  grainline_refusal(${p} help 0 "Usage:" --help)
endforeach()
grainline_refusal(contact_lines help 0 "usage: contact_lines" --help)
foreach(p bench_analysis bench_throughput random_walk_convergence study_neighbor study_sleep study_stability
          study_stiffness study_timestep)
  grainline_refusal(${p} help 0 "usage:" --help)
endforeach()
grainline_refusal(hello unknown_option 1 "hello: error: The following argument was not expected: --bogus" --bogus)

# Numbers: negative counts are refused, not wrapped to 2^64 - n; NaN and negative physics.
grainline_refusal(pile_2d particles_negative 1 "pile_2d: error: --particles: '-5'" --particles -5 --out @OUT@)
grainline_refusal(pile_2d particles_zero 1 "--particles: '0'" --particles 0 --out @OUT@)
grainline_refusal(pile_2d seed_negative 1 "--seed: '-1'" --seed -1 --out @OUT@)
grainline_refusal(pile_2d kn_negative 1 "--kn: '-1e5' must be > 0" --kn -1e5 --out @OUT@)
grainline_refusal(pile_2d kn_nan 1 "--kn: 'nan' is not a finite number" --kn nan --out @OUT@)
grainline_refusal(pile_2d time_limit_negative 1 "--time-limit: '-1' must be > 0" --time-limit -1 --out @OUT@)
grainline_refusal(pile_2d time_limit_nan 1 "--time-limit: 'nan' is not a finite number" --time-limit nan --out @OUT@)
grainline_refusal(pile_2d ke_negative 1 "--ke: '-1' must be > 0" --ke -1 --out @OUT@)
grainline_refusal(pile_2d ke_nan 1 "--ke: 'nan' is not a finite number" --ke nan --out @OUT@)
grainline_refusal(pile_2d kn_trailing_text 1 "--kn: '1e5xyz' is not a number" --kn 1e5xyz --out @OUT@)
grainline_refusal(pile_2d base_negative 1 "--base: '-3' must be >= 0" --base -3 --out @OUT@)
grainline_refusal(pile_2d progress_nan 1 "--progress: 'nan'" --progress nan --out @OUT@)
grainline_refusal(pile_2d sleep_speed_negative 1 "--sleep-speed: '-1'" --sleep-speed -1 --out @OUT@)
grainline_refusal(pile_3d particles_negative 1 "pile_3d: error: --particles: '-5'" --particles -5 --out @OUT@)
grainline_refusal(silo_2d fill_zero 1 "silo_2d: error: --fill: '0' must be > 0" --fill 0 --out @OUT@)
grainline_refusal(silo_2d fill_negative 1 "--fill: '-1' must be > 0" --fill -1 --out @OUT@)
grainline_refusal(silo_2d width_nan 1 "--width: 'nan' is not a finite number" --width nan --out @OUT@)
grainline_refusal(silo_2d width_two 1 "--width: '2' must be > 2" --width 2 --out @OUT@)
grainline_refusal(silo_2d particles_negative 1 "--particles: '-5'" --particles -5 --out @OUT@)
grainline_refusal(silo_3d depth_negative 1 "silo_3d: error: --depth: '-1' must be > 0" --depth -1 --out @OUT@)
grainline_refusal(quickstart realizations_zero 1 "quickstart: error: --realizations: '0'" --realizations 0 --out @OUT@)
grainline_refusal(quickstart realizations_one 1 "--realizations: '1' is out of range" --realizations 1 --out @OUT@)
grainline_refusal(quickstart particles_negative 1 "--particles: '-5'" --particles -5 --out @OUT@)
grainline_refusal(quickstart threads_negative 1 "--threads: '-2'" --threads -2 --out @OUT@)
grainline_refusal(confirmatory protocol_unknown 1 "confirmatory: error: --protocol: P9 not in" --protocol P9 --out @OUT@)
grainline_refusal(confirmatory protocol_missing 1 "--protocol is required" --out @OUT@)
grainline_refusal(confirmatory count_zero 1 "--count: '0' is out of range" --protocol P1 --count 0 --out @OUT@)
grainline_refusal(confirmatory stop_at_malformed 1 "--stop-at: '25:00' is not HH:MM" --protocol P1 --stop-at 25:00 --out @OUT@)
grainline_refusal(paper realizations_one 1 "--realizations: '1'" fig2 --realizations 1 --out @OUT@)
grainline_refusal(paper seed_negative 1 "--seed: '-1'" fig2 --seed -1 --out @OUT@)
grainline_refusal(contact_lines kn_trailing_text 1 "contact_lines: error: --kn: '1e5xyz' is not a number"
                  ${PROJECT_SOURCE_DIR}/tests/data/lammps/atoms.dump --kn 1e5xyz --out @OUT@)
grainline_refusal(contact_lines base_type_text 1 "--base-type: 'abc' is not an integer"
                  ${PROJECT_SOURCE_DIR}/tests/data/lammps/atoms.dump --base-type abc --out @OUT@)
grainline_refusal(contact_lines cell_zero 1 "--cell: '0' must be > 0"
                  ${PROJECT_SOURCE_DIR}/tests/data/lammps/atoms.dump --cell 0 --out @OUT@)
grainline_refusal(contact_lines no_dump 1 "needs one or two dump files" --out @OUT@)
grainline_refusal(contact_lines missing_dump 1 "no_such.dump': no such file" no_such.dump --out @OUT@)
grainline_refusal(contact_lines unknown_option 1 "unknown option --bogus" --bogus)
grainline_refusal(contact_lines kn_needs_value 1 "--kn needs a value" ${PROJECT_SOURCE_DIR}/tests/data/lammps/atoms.dump --kn)

# Output folders: checked before any work; a refusal creates nothing.
grainline_refusal(pile_2d out_is_file 1 "pile_2d: error: --out: '" --out @FILE@)
grainline_refusal(pile_2d out_under_file 1 "which is a file, not a folder" --out @FILE@/sub)
grainline_refusal(pile_2d out_empty 1 "--out" --out=)
if(EXISTS /sys/kernel)
  grainline_refusal(pile_2d out_unwritable 1 "--out: cannot write into the output folder '/sys/kernel'" --out /sys/kernel)
  grainline_refusal(quickstart out_unwritable 1 "--out: cannot write into the output folder '/sys/kernel'"
                    --out /sys/kernel)
  grainline_refusal(silo_2d out_uncreatable 1 "--out: cannot create the output folder '/sys/kernel/grainline'"
                    --out /sys/kernel/grainline)
endif()
grainline_refusal(silo_3d out_under_file 1 "which is a file" --out @FILE@/x/y)
grainline_refusal(quickstart out_is_file 1 "is a file, not a folder" --out @FILE@)
grainline_refusal(paper out_is_file 1 "is a file, not a folder" fig2 --out @FILE@)
grainline_refusal(contact_lines out_is_file 1 "is a file, not a folder"
                  ${PROJECT_SOURCE_DIR}/tests/data/lammps/atoms.dump --out @FILE@)

# Sizes checked before casting or allocating.
grainline_refusal(pile_2d base_1e10 1 "2D pile: a base half width of 1e+10 d_p needs ~2e+10 fixed grains"
                  --base 1e10 --out @OUT@)
grainline_refusal(pile_2d hopper_base_1e10 1 "2D hopper: a base half width of 1e+10 d_p" --hopper --base 1e10 --out @OUT@)
grainline_refusal(pile_3d base_1e6 1 "3D pile: a base radius of 1e+06 d_p needs" --base 1e6 --out @OUT@)
grainline_refusal(pile_3d base_1e10 1 "3D pile: a base radius of 1e+10 d_p needs" --base 1e10 --out @OUT@)
grainline_refusal(silo_2d width_1e9 1 "2D silo: width 1e+09 d_p filled to 1.2e+10 d_p takes" --width 1e9 --out @OUT@)
grainline_refusal(silo_2d width_1e9_few_grains 1 "2D silo: a width of 1e+09 d_p needs"
                  --width 1e9 --particles 10 --out @OUT@)
grainline_refusal(silo_3d width_1e5 1 "3D silo: width 100000 x depth" --width 1e5 --out @OUT@)
grainline_refusal(contact_lines atom_far_away 1 "Grid::covering: the extent [0, 100000] x [0, 0.2] m in cells of 0.01 x 0.01 m"
                  ${PROJECT_SOURCE_DIR}/tests/data/lammps/far_atom.dump --out @OUT@)

# Benchmarks: the same checks by hand-written parsers.
grainline_refusal(bench_throughput steps_text 1 "bench_throughput: error: --steps: 'abc' is not an integer" --steps abc)
grainline_refusal(bench_throughput steps_negative 1 "--steps: '-1'" --steps -1)
grainline_refusal(bench_throughput tile_zero 1 "--tile: '0'" --tile 0)
grainline_refusal(bench_throughput threads_gone 1 "unknown option --threads" --threads 2)
grainline_refusal(bench_throughput no_input 1 "--input FILE is required")
grainline_refusal(bench_throughput input_missing 1 "--input: 'no_such.data': no such file" --input no_such.data)
grainline_refusal(bench_throughput scene_unknown 1 "--scene: 'abc' is not one of the choices" --scene abc)
grainline_refusal(bench_analysis lines_negative 1 "bench_analysis: error: --lines: '-1'" --lines -1)
grainline_refusal(bench_analysis lines_text 1 "--lines: 'x'" --lines x)
grainline_refusal(bench_analysis out_is_file 1 "OUTDIR: '" @FILE@)
grainline_refusal(random_walk_convergence ensemble_one 1 "--ensemble: 1 pile has no jackknife error" --ensemble 1 --out @OUT@)
grainline_refusal(random_walk_convergence particles_text 1 "--particles: '3e3x'" --particles 3e3x --out @OUT@)
grainline_refusal(study_neighbor particles_text 1 "study_neighbor: error: --particles: 'abc'" --particles abc --out @OUT@)
grainline_refusal(study_stability seeds_negative 1 "--seeds: '-3'" --seeds -3 --out @OUT@)
grainline_refusal(study_timestep out_is_file 1 "is a file, not a folder" --out @FILE@)
grainline_refusal(study_sleep unknown_option 1 "unknown option --bogus" --bogus)
grainline_refusal(study_stiffness needs_value 1 "--out needs a value" --out)

# A run whose grains mostly left is a failure, not "settled" (LAMMPS stops on lost atoms):
# status 1, a message with the counts, no outputs (the folder made at the start stays empty).
# k_n = 1e-3 N/m: the 20 grains fall through the base in 10 steps. (With the batch
# inserter: fix pour's grains come in at their fall speed and overlap one another by more
# than half a radius at this k_n, which the stability guard stops first, also status 1.)
set(empty_out_ok ON)
grainline_refusal(pile_2d grains_lost 1 "pile_2d: error: 20 of 20 poured grains left the domain and 0 rest"
                  --particles 20 --kn 1e-3 --inserter batch --progress 0 --out @OUT@)
# (The silo's rule is a doctest, programs/test_program_args: k_n = 1e-3 there trips the
# stability guard on the rough walls first, also status 1.)
unset(empty_out_ok)
