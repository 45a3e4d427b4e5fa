# The check itself: runs check_includes.cmake over the tree bad/ and requires it to fail with exactly
# the violations planted there, each named (an upward include between folders, an include of apps/
# through an include directory, the framework including the DDS layer inside components/, a source
# of components/ in none of its layers), and no others.
# Run: cmake -DCHECK=<check_includes.cmake> -DBAD=<bad tree> -P expect_violations.cmake
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${BAD} -DNO_EXCEPTIONS=1 -P ${CHECK}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX REPLACE "[ \t\r\n]+" " " text "${out} ${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "the layering check passed a tree with violations:\n${out}${err}")
endif()
set(expected
  "components/core/node.cpp: #include \"commands.h\" (apps/commands.h): components/core/ may include only layers below it"
  "components/framework/step.h: #include \"wire.h\" (components/dds/wire.h): components/framework/ may include only layers below it"
  "plant/model.cpp: #include \"mpc/ctrl.h\" (mpc/ctrl.h): plant/ may include only layers below it"
  "components/loose.cpp: in no layer"
  "4 include(s) against the folder order")
foreach(e IN LISTS expected)
  string(FIND "${text}" "${e}" at)
  if(at LESS 0)
    message(FATAL_ERROR "the layering check did not report: ${e}\nIt said:\n${out}${err}")
  endif()
endforeach()
message(STATUS "the layering check refused the 4 planted violations of ${BAD}")
