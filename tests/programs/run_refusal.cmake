# One program-level check (registered by grainline_refusal() in tests/programs/refusals.cmake):
# runs PROGRAM with ARGS (separated by '|'; @OUT@ is replaced by a fresh scratch path, @FILE@
# by a regular file made first), and checks the exit status (EXPECT_RC), that stderr
# (or stdout with STREAM=stdout) contains EXPECT, that a refusal is one line on stderr,
# and that nothing was written: @OUT@ does not exist afterwards (or, with EMPTY_OUT_OK, is
# an empty folder: a run that failed after it started), and the scratch folder holds
# nothing but @FILE@.
#   cmake -DPROGRAM=... -DARGS=... -DEXPECT_RC=1 -DEXPECT=... -DSCRATCH=... -P run_refusal.cmake
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${SCRATCH}")
file(MAKE_DIRECTORY "${SCRATCH}")
set(out "${SCRATCH}/out")
set(afile "${SCRATCH}/a_file")
file(WRITE "${afile}" "not a folder\n")
string(REPLACE "@OUT@" "${out}" args "${ARGS}")
string(REPLACE "@FILE@" "${afile}" args "${args}")
string(REPLACE "|" ";" args "${args}")
execute_process(COMMAND "${PROGRAM}" ${args} WORKING_DIRECTORY "${SCRATCH}"
                OUTPUT_VARIABLE out_text ERROR_VARIABLE err_text RESULT_VARIABLE rc TIMEOUT 20)
set(what "${PROGRAM} ${args}")
if(NOT "${rc}" STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "${what}: exit status ${rc}, expected ${EXPECT_RC}\nstdout:\n${out_text}\nstderr:\n${err_text}")
endif()
if(STREAM STREQUAL "stdout")
  set(text "${out_text}")
else()
  set(text "${err_text}")
endif()
string(FIND "${text}" "${EXPECT}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${what}: ${STREAM} lacks '${EXPECT}'\nstdout:\n${out_text}\nstderr:\n${err_text}")
endif()
if(NOT EXPECT_RC EQUAL 0)
  string(STRIP "${err_text}" s)
  if(EMPTY_OUT_OK)
    # A run that failed after it started: its header line, then the one line of the error.
    string(REGEX REPLACE "^[^\n]*\n" "" s "${s}")
  endif()
  string(FIND "${s}" "\n" nl)
  if(NOT nl EQUAL -1)
    message(FATAL_ERROR "${what}: a refusal must be one line on stderr, got:\n${err_text}")
  endif()
  if(EMPTY_OUT_OK AND IS_DIRECTORY "${out}")
    # A run that failed after its start (grains lost): the folder made at the start stays,
    # empty; no output of the failed run.
    file(GLOB written "${out}/*" "${out}/.*")
    if(written)
      message(FATAL_ERROR "${what}: failed, yet wrote ${written}")
    endif()
    file(REMOVE_RECURSE "${out}")
  endif()
  if(EXISTS "${out}")
    message(FATAL_ERROR "${what}: refused, yet wrote ${out}")
  endif()
  file(GLOB left RELATIVE "${SCRATCH}" "${SCRATCH}/*" "${SCRATCH}/.*")
  list(REMOVE_ITEM left "a_file")
  if(left)
    message(FATAL_ERROR "${what}: refused, yet wrote ${left} in its working folder")
  endif()
endif()
