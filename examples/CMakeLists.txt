# One program per scene or paper figure. grainline_example(name src...) builds one.
# The examples parse their command lines with CLI11 (Debian: libcli11-dev).
find_package(CLI11 CONFIG)
if(NOT CLI11_FOUND)
  message(WARNING "CLI11 not found (apt-get install libcli11-dev): examples are not built")
  return()
endif()
function(grainline_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE grainline::grainline grainline_warnings CLI11::CLI11)
  # The argument checks and main wrapper every program shares (program_args.hpp, cli_args.hpp).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/examples/support)
endfunction()
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS example_sources)
  get_filename_component(stem ${src} NAME_WE)
  grainline_example(${stem} ${src})
endforeach()
add_subdirectory(paper)
