# Dependencies point down: the layers of the tree in order, each of which may include only the
# layers before it (and generated headers: idl/, protobuf, idlc). A layer is a folder of the tree,
# or a sub-folder of components/ (one per library: measures/ is its bottom, launcher/ its top).
# apps/ is the program and comes last; no library folder includes it.
# Run: cmake -DROOT=<source tree> -P check_includes.cmake
#
# A quoted #include is resolved as the compiler would: beside the including file, then from the
# source root, then (a bare name reached through a target's include directories) by the one layer
# holding a header of that name; a name found nowhere is generated or external, and allowed. A
# source file in a folder that is split into layers but in none of them (components/x.cpp) is an
# error: it would escape the order.

cmake_minimum_required(VERSION 3.25)

# Bottom first. recording/ (issue 5) sits above plant/ (its tools read a PlantConfig).
set(FOLDERS components/measures components/core components/framework components/security components/dds
  components/launcher plant gateway planner estimator mpc recording apps)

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

# The layer of a path relative to ROOT: the longest entry of FOLDERS it lies in, "" if none.
function(layer_of path out)
  set(best "")
  foreach(layer IN LISTS FOLDERS)
    string(LENGTH "${layer}" n)
    string(LENGTH "${best}" nb)
    string(FIND "${path}" "${layer}/" at)
    if(at EQUAL 0 AND n GREATER nb)
      set(best "${layer}")
    endif()
  endforeach()
  set(${out} "${best}" PARENT_SCOPE)
endfunction()

set(errors 0)

# Every source of every layer, and of every folder split into layers (to catch those in none).
set(globs)
foreach(layer IN LISTS FOLDERS)
  list(APPEND globs "${layer}")
  if(layer MATCHES "/")
    string(REGEX MATCH "^[^/]+" parent "${layer}")
    list(APPEND globs "${parent}")
  endif()
endforeach()
list(REMOVE_DUPLICATES globs)
set(sources)
foreach(folder IN LISTS globs)
  file(GLOB_RECURSE found RELATIVE "${ROOT}" "${ROOT}/${folder}/*.h" "${ROOT}/${folder}/*.hpp"
    "${ROOT}/${folder}/*.cpp" "${ROOT}/${folder}/*.cc")
  list(APPEND sources ${found})
endforeach()
list(REMOVE_DUPLICATES sources)
list(SORT sources)
set(layered)
foreach(f IN LISTS sources)
  layer_of("${f}" layer)
  if(layer STREQUAL "")
    message(SEND_ERROR "${f}: in no layer (a folder of ${ORDER}); move it into the one it belongs to")
    math(EXPR errors "${errors} + 1")
    continue()
  endif()
  list(APPEND layered "${f}")
  set("layer_${f}" "${layer}")
endforeach()

# Every header of every layer, by name, for bare includes reached through include directories.
foreach(f IN LISTS layered)
  if(f MATCHES "\\.(h|hpp)$")
    get_filename_component(name "${f}" NAME)
    list(APPEND "holders_${name}" "${layer_${f}}")
    list(REMOVE_DUPLICATES "holders_${name}")
  endif()
endforeach()

foreach(f IN LISTS layered)
  set(own "${layer_${f}}")
  list(FIND FOLDERS "${own}" own_rank)
  get_filename_component(dir "${ROOT}/${f}" DIRECTORY)
  file(STRINGS "${ROOT}/${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*$" "\\1" inc "${line}")
    set(target "")
    if(EXISTS "${dir}/${inc}" AND NOT IS_DIRECTORY "${dir}/${inc}")
      file(RELATIVE_PATH rel "${ROOT}" "${dir}/${inc}")
      layer_of("${rel}" target)
      set(shown "${rel}")
    elseif(EXISTS "${ROOT}/${inc}" AND NOT IS_DIRECTORY "${ROOT}/${inc}")
      layer_of("${inc}" target)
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
      continue()  # generated (config.pb.h, foresight.h, ...), external, or idl/, tests/, docs/
    endif()
    list(FIND FOLDERS "${target}" target_rank)
    if(target_rank GREATER own_rank)
      if("${f}:${shown}" IN_LIST EXCEPTIONS)
        message(STATUS "${f}: includes ${shown} (known exception, see EXCEPTIONS)")
        continue()
      endif()
      message(SEND_ERROR "${f}: #include \"${inc}\" (${shown}): ${own}/ may include only layers below it (${ORDER})")
      math(EXPR errors "${errors} + 1")
    endif()
  endforeach()
endforeach()

list(LENGTH sources n)
if(errors GREATER 0)
  message(FATAL_ERROR "${errors} include(s) against the folder order, in ${n} files")
endif()
message(STATUS "include layering: ${n} files, layers in order: ${ORDER}")
