# libFuzzer targets (-DGRAINLINE_FUZZ=ON, clang only): the LAMMPS dump reader and the
# checkpoint loaders, under AddressSanitizer and UndefinedBehaviorSanitizer. Seeds in
# corpus/; scripts/fuzz.sh builds and runs each for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRAINLINE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
foreach(t fuzz_lammps_dump fuzz_checkpoint)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE grainline::grainline)
  target_compile_options(${t} PRIVATE ${_fuzz_flags} -O1)
  target_link_options(${t} PRIVATE ${_fuzz_flags})
endforeach()
# Seed maker: an ordinary program (no libFuzzer main), same sanitizers.
add_executable(make_checkpoint_seeds make_checkpoint_seeds.cpp)
target_link_libraries(make_checkpoint_seeds PRIVATE grainline::grainline)
target_compile_options(make_checkpoint_seeds PRIVATE -fsanitize=address,undefined -O1 -g)
target_link_options(make_checkpoint_seeds PRIVATE -fsanitize=address,undefined)
