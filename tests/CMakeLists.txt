# Every tests/<area>/test_*.cpp is one doctest executable; each TEST_CASE becomes one
# CTest test (doctest_discover_tests), so `ctest -R restitution` runs just that check.
find_package(doctest REQUIRED)
include(doctest)

add_library(grainline_test_main OBJECT test_main.cpp)
target_link_libraries(grainline_test_main PUBLIC doctest::doctest)

file(GLOB_RECURSE grainline_test_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
list(FILTER grainline_test_sources EXCLUDE REGEX "/consumer/")
foreach(src IN LISTS grainline_test_sources)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  get_filename_component(dir ${rel} DIRECTORY)
  get_filename_component(stem ${rel} NAME_WE)
  set(target ${dir}_${stem})
  add_executable(${target} ${src} $<TARGET_OBJECTS:grainline_test_main>)
  target_link_libraries(${target} PRIVATE grainline::grainline grainline_warnings doctest::doctest)
  # tests/programs: the argument checks the examples and benchmarks share.
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/examples/support)
  target_compile_definitions(${target} PRIVATE
    GRAINLINE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    GRAINLINE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  # A ctest name is cut at ';' (a list separator), and doctest runs no case for a filter
  # that matches none and still exits 0: such a test would pass having checked nothing.
  # The summary line "test cases: 0 |" fails it instead.
  doctest_discover_tests(${target} TEST_PREFIX "${dir}/" WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                         PROPERTIES FAIL_REGULAR_EXPRESSION "test cases: *0 [|]")
endforeach()
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
# -DGRAINLINE_TEST_SET="a;b;..." (scripts/sanitize-tests.sh): one target, grainline_test_set,
# that builds just those tests, in parallel (the Makefile generator builds the targets of
# one `cmake --build --target a b` one after the other).
if(GRAINLINE_TEST_SET)
  add_custom_target(grainline_test_set)
  foreach(t IN LISTS GRAINLINE_TEST_SET)
    if(NOT TARGET ${t})
      message(FATAL_ERROR "GRAINLINE_TEST_SET: no test target '${t}'")
    endif()
    add_dependencies(grainline_test_set ${t})
  endforeach()
endif()

# Each public header compiles on its own (no hidden include-order dependencies).
file(GLOB_RECURSE grainline_public_headers CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/include/grainline/*.hpp)
if(NOT MPI_CXX_FOUND)
  # It stops with #error without MPI, by design; builds with MPI compile it alone too.
  list(FILTER grainline_public_headers EXCLUDE REGEX "/mpi_ensemble\\.hpp$")
endif()
set(header_tus)
foreach(h IN LISTS grainline_public_headers)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/include ${h})
  string(MAKE_C_IDENTIFIER ${rel} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${rel}>\n#include <${rel}>  // include guard works\n")
  list(APPEND header_tus ${tu})
endforeach()
add_library(grainline_headers_alone OBJECT ${header_tus})
target_link_libraries(grainline_headers_alone PRIVATE grainline::grainline grainline_warnings)
if(MPI_CXX_FOUND)
  target_link_libraries(grainline_headers_alone PRIVATE MPI::MPI_CXX)
endif()
# Make the header check part of `ctest`: a test that builds the object library.
add_test(NAME headers/each_public_header_compiles_alone
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target grainline_headers_alone)

# The installed package works for a consumer: install to a scratch prefix, then configure
# and build tests/consumer against it with find_package(grainline CONFIG REQUIRED).
add_test(NAME consumer/find_package_against_install
         COMMAND ${CMAKE_COMMAND}
           -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
           -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
           -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer/find_package_against_install PROPERTIES TIMEOUT 600)

# The LAMMPS round trip (tests/io/test_lammps_deck.cpp) runs a deck with lmp where it is
# installed (Debian package lammps); without it only the deck's text is tested.
find_program(GRAINLINE_LMP_EXECUTABLE lmp)
if(GRAINLINE_LMP_EXECUTABLE AND TARGET io_test_lammps_deck)
  target_compile_definitions(io_test_lammps_deck PRIVATE
    GRAINLINE_LMP="${GRAINLINE_LMP_EXECUTABLE}")
  message(STATUS "grainline: LAMMPS round-trip test with ${GRAINLINE_LMP_EXECUTABLE}")
  # ... and the same deck on 2 ranks, as on a cluster (OpenMPI's mpirun).
  find_program(GRAINLINE_MPIRUN_EXECUTABLE mpirun)
  if(GRAINLINE_MPIRUN_EXECUTABLE)
    target_compile_definitions(io_test_lammps_deck PRIVATE
      GRAINLINE_MPIRUN="${GRAINLINE_MPIRUN_EXECUTABLE}")
  endif()
endif()

# contact_lines on a plain LAMMPS dump (default %g, `compute pair/local dist fx fy fz`
# under other compute ids), in one command: the columns are recognised, F_n is the
# projected force vector, and the 78 contacts of tests/io/test_lammps_dump.cpp are found.
if(GRAINLINE_BUILD_EXAMPLES)
  add_test(NAME examples/contact_lines_on_a_plain_lammps_dump
           COMMAND contact_lines ${CMAKE_CURRENT_SOURCE_DIR}/data/lammps/plain_atoms.dump
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/lammps/plain_pairs.dump
                   --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/contact_lines_plain)
  set_tests_properties(examples/contact_lines_on_a_plain_lammps_dump PROPERTIES
    PASS_REGULAR_EXPRESSION "dist fx fy fz \\(recognised from 4 columns c_1\\).*timestep 160000: 66 particles \\(45 bulk\\), 78 contacts")
endif()

# The confirmatory study's registered analysis (scripts/confirmatory_analysis.py, standard
# library only) on synthetic summaries with closed-form answers: D, J, their errors, Holm.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME scripts/confirmatory_analysis_known_answers
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_confirmatory_analysis.py)
  # Its secondary measures (scripts/confirmatory_secondary.py): the earlier dips, D_RW - D_DEM,
  # the asymmetry, the Janssen fits with their jackknife, against closed forms.
  add_test(NAME scripts/confirmatory_secondary_known_answers
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_confirmatory_secondary.py)
endif()

# Its figures (scripts/plot_confirmatory.py) on synthetic summaries: the drawn curves, bands
# and asymmetry against closed forms, the refusal of the study's folders before full n, the
# TEST DATA stamp. They need numpy and matplotlib: Debian's /usr/bin/python3
# (python3-matplotlib) or the interpreter found above, whichever has them; else skipped.
set(grainline_plot_python "")
foreach(py IN ITEMS /usr/bin/python3 ${Python3_EXECUTABLE})
  if(NOT grainline_plot_python AND EXISTS "${py}")
    execute_process(COMMAND ${py} -c "import numpy, matplotlib"
                    RESULT_VARIABLE grainline_plot_rc OUTPUT_QUIET ERROR_QUIET)
    if(grainline_plot_rc EQUAL 0)
      set(grainline_plot_python ${py})
    endif()
  endif()
endforeach()
if(grainline_plot_python)
  add_test(NAME scripts/plot_confirmatory_known_answers
           COMMAND ${grainline_plot_python} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_confirmatory.py)
else()
  message(STATUS "grainline: no python3 with numpy and matplotlib (apt-get install python3-matplotlib): "
                 "scripts/plot_confirmatory_known_answers is not registered")
endif()
