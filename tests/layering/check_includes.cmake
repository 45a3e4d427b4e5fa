# Dependencies point down: the folders of the tree in order, each of which may include only the
# folders before it (and generated headers: idl/, protobuf, idlc). apps/ is the program and comes
# last; no library folder includes it. Run: cmake -DROOT=<source tree> -P check_includes.cmake
#
# A quoted #include is resolved as the compiler would: beside the including file, then from the
# source root, then (a bare name reached through a target's include directories) by the one folder
# holding a header of that name; a name found nowhere is generated or external, and allowed.

cmake_minimum_required(VERSION 3.25)

# Bottom first. recording/ (issue 5) sits above plant/ (its tools read a PlantConfig).
set(FOLDERS components plant gateway planner estimator mpc recording apps)

# Files (relative to ROOT) allowed one include against the order (none today).
set(EXCEPTIONS)
if(NOT ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<source tree> [-DNO_EXCEPTIONS=1] -P check_includes.cmake")
endif()
if(NO_EXCEPTIONS)
  set(EXCEPTIONS)
endif()
get_filename_component(ROOT "${ROOT}" ABSOLUTE)
string(REPLACE ";" " <- " ORDER "${FOLDERS}")

# Every header of every folder, by name, for bare includes reached through include directories.
set(sources)
foreach(folder IN LISTS FOLDERS)
  file(GLOB_RECURSE found RELATIVE "${ROOT}" "${ROOT}/${folder}/*.h" "${ROOT}/${folder}/*.hpp"
    "${ROOT}/${folder}/*.cpp" "${ROOT}/${folder}/*.cc")
  list(APPEND sources ${found})
endforeach()
list(SORT sources)
foreach(f IN LISTS sources)
  if(f MATCHES "\\.(h|hpp)$")
    get_filename_component(name "${f}" NAME)
    string(REGEX MATCH "^[^/]+" folder "${f}")
    list(APPEND "holders_${name}" "${folder}")
    list(REMOVE_DUPLICATES "holders_${name}")
  endif()
endforeach()

set(errors 0)
foreach(f IN LISTS sources)
  string(REGEX MATCH "^[^/]+" own "${f}")
  list(FIND FOLDERS "${own}" own_rank)
  get_filename_component(dir "${ROOT}/${f}" DIRECTORY)
  file(STRINGS "${ROOT}/${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*$" "\\1" inc "${line}")
    set(target "")
    if(EXISTS "${dir}/${inc}" AND NOT IS_DIRECTORY "${dir}/${inc}")
      file(RELATIVE_PATH rel "${ROOT}" "${dir}/${inc}")
      string(REGEX MATCH "^[^/]+" target "${rel}")
      set(shown "${rel}")
    elseif(EXISTS "${ROOT}/${inc}" AND NOT IS_DIRECTORY "${ROOT}/${inc}")
      string(REGEX MATCH "^[^/]+" target "${inc}")
      set(shown "${inc}")
    elseif(NOT inc MATCHES "/")
      set(holders ${holders_${inc}})
      list(LENGTH holders n)
      if(n GREATER 1)
        message(SEND_ERROR "${f}: #include \"${inc}\" is ambiguous (a header of that name is in: ${holders}); name its folder")
        math(EXPR errors "${errors} + 1")
        continue()
      elseif(n EQUAL 1)
        set(target "${holders}")
        set(shown "${holders}/${inc}")
      endif()
    endif()
    if(target STREQUAL "")
      continue()  # generated (config.pb.h, foresight.h, ...) or external
    endif()
    list(FIND FOLDERS "${target}" target_rank)
    if(target_rank LESS 0)
      continue()  # idl/, tests/, docs/: not a library folder
    endif()
    if(target_rank GREATER own_rank)
      if("${f}:${shown}" IN_LIST EXCEPTIONS)
        message(STATUS "${f}: includes ${shown} (known exception, see EXCEPTIONS)")
        continue()
      endif()
      message(SEND_ERROR "${f}: #include \"${inc}\" (${shown}): ${own}/ may include only folders below it (${ORDER})")
      math(EXPR errors "${errors} + 1")
    endif()
  endforeach()
endforeach()

list(LENGTH sources n)
if(errors GREATER 0)
  message(FATAL_ERROR "${errors} include(s) against the folder order, in ${n} files")
endif()
message(STATUS "include layering: ${n} files, folders in order: ${ORDER}")
