# The paper's figures: one driver with a subcommand per figure (see paper.cpp).
grainline_example(paper paper.cpp)
grainline_example_with_mpi(paper)
if(GRAINLINE_BUILD_TESTS)
  add_test(NAME paper/driver_reuses_an_ensemble_only_for_the_same_size_seed_and_source
           COMMAND ${CMAKE_COMMAND} -DPAPER=$<TARGET_FILE:paper> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/reuse_test
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_reuse.cmake)
endif()
