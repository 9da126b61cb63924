# check_includes.cmake: the seam rule "no module includes another" (docs/architecture.md).
#   cmake -DROOT=<source tree> -P check_includes.cmake
# Every file under modules/<a>/ and coupling/<c>/ may include core/ headers and its own folder's,
# never another module's or coupler's (nor drivers/): modules share data only through the core
# seam types. Fails (exit code 1) listing file:line and the rule for each stray include.
cmake_minimum_required(VERSION 3.20)
if(NOT ROOT)
  message(FATAL_ERROR "check_includes.cmake: pass -DROOT=<source tree>")
endif()
get_filename_component(ROOT "${ROOT}" ABSOLUTE)
# Benchmarks and studies that still live in modules/ and drive whole simulations (they are not part
# of the module libraries and move to drivers/ with the layout work of issue 12): exempt, by name.
set(exempt
    modules/contact_morse/bench_contact.cpp
    modules/membrane_sl/bench_membrane.cpp
    modules/membrane_sl/study_resolution.cpp
    modules/membrane_sl/study_shape.cpp
    modules/membrane_sl/stretching.cpp)
file(GLOB_RECURSE files RELATIVE "${ROOT}" "${ROOT}/modules/*.hpp" "${ROOT}/modules/*.cpp"
     "${ROOT}/coupling/*.hpp" "${ROOT}/coupling/*.cpp")
list(SORT files)
set(bad "")
set(count 0)
foreach(f IN LISTS files)
  if(f IN_LIST exempt)
    continue()
  endif()
  string(REGEX MATCH "^(modules|coupling)/[^/]+" own "${f}")
  file(READ "${ROOT}/${f}" text)
  # One list element per line (escape what CMake lists would interpret).
  string(REPLACE ";" "<sc>" text "${text}")
  string(REPLACE "[" "<lb>" text "${text}")
  string(REPLACE "]" "<rb>" text "${text}")
  string(REPLACE "\\" "<bs>" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(n 0)
  foreach(line IN LISTS lines)
    math(EXPR n "${n} + 1")
    if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*[\"<]([^\">]+)[\">]")
      continue()
    endif()
    set(inc "${CMAKE_MATCH_1}")
    set(stray "")
    if(inc MATCHES "^(modules|coupling)/[^/]+")
      if(NOT CMAKE_MATCH_0 STREQUAL own)
        set(stray "${CMAKE_MATCH_0}")
      endif()
    elseif(inc MATCHES "^drivers/")
      set(stray "drivers")
    elseif(inc MATCHES "\\.\\./")
      set(stray "a relative path out of ${own}")
    endif()
    if(stray)
      string(APPEND bad "  ${f}:${n}: includes \"${inc}\" (${stray})\n")
      math(EXPR count "${count} + 1")
    endif()
  endforeach()
endforeach()
if(count GREATER 0)
  message(FATAL_ERROR "Seam rule broken: a file of a module or coupler includes another module's, coupler's or "
                      "driver's header (${count} include(s)):\n${bad}"
                      "Modules and couplers include only core/ and their own folder; share data through the core "
                      "seam types (core/seams.hpp, core/entity_forces.hpp) published as fields (docs/architecture.md).")
endif()
list(LENGTH files nfiles)
message(STATUS "Seam rule: ${nfiles} files of modules/ and coupling/ include only core/ and their own folder")
