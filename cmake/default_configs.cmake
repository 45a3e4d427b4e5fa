# Writes every component's full default configuration (`foresight config --print-default KIND`) to
# OUT/KIND.textproto: the default configurations the installed program ships in
# <prefix>/share/foresight/configs. Run: cmake -DFORESIGHT=<program> -DOUT=<folder> -P default_configs.cmake
cmake_minimum_required(VERSION 3.25)
if(NOT FORESIGHT OR NOT OUT)
  message(FATAL_ERROR "usage: cmake -DFORESIGHT=<program> -DOUT=<folder> -P default_configs.cmake")
endif()

# The program names its kinds when asked for an unknown one: "... (known: plant planner ...)".
execute_process(COMMAND "${FORESIGHT}" config --print-default "?" RESULT_VARIABLE rc
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX MATCH "\\(known:([^)]*)\\)" known "${out}${err}")
if(NOT known)
  message(FATAL_ERROR "${FORESIGHT} config --print-default did not list its kinds (got: ${out}${err})")
endif()
string(STRIP "${CMAKE_MATCH_1}" kinds)
string(REPLACE " " ";" kinds "${kinds}")

file(MAKE_DIRECTORY "${OUT}")
foreach(kind IN LISTS kinds)
  execute_process(COMMAND "${FORESIGHT}" config --print-default ${kind} RESULT_VARIABLE rc
    OUTPUT_FILE "${OUT}/${kind}.textproto.new" ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${FORESIGHT} config --print-default ${kind} failed (${rc}): ${err}")
  endif()
  # Rewritten only when changed, so that an unchanged default keeps its time stamp.
  file(COPY_FILE "${OUT}/${kind}.textproto.new" "${OUT}/${kind}.textproto" ONLY_IF_DIFFERENT)
  file(REMOVE "${OUT}/${kind}.textproto.new")
endforeach()
