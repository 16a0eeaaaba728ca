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
