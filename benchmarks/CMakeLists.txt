# Cost-versus-error studies and throughput side by side with LAMMPS. Each program prints a
# table and writes CSV; scripts/ turns the CSV into PNG charts.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE grainline::grainline grainline_warnings)
  # The argument checks and main wrapper shared with the examples (program_args.hpp).
  target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/examples/support)
endforeach()

# The N sweep's LAMMPS boxes are grainline's (benchmarks/check_tile_box3d.cmake).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME benchmarks/tile_box3d_makes_the_boxes_bench_throughput_tiles
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:bench_throughput> -DPYTHON=${Python3_EXECUTABLE}
                   -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/tile_box3d_test
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tile_box3d.cmake)
  set_tests_properties(benchmarks/tile_box3d_makes_the_boxes_bench_throughput_tiles PROPERTIES TIMEOUT 120)
endif()
