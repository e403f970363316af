# Injected with -DCMAKE_PROJECT_INCLUDE=... when building against ROS 2 from PyPI wheels.
#
# The message wheels export *__rosidl_generator_py targets whose INTERFACE_INCLUDE_DIRECTORIES
# name include directories of the machine the wheels were built on (a Python and a NumPy under
# /opt/python/...). CMake refuses to generate with a non-existent include path, so at the end of
# configuration every imported target's include directories that do not exist are replaced by
# this interpreter's Python and NumPy include directories. On a normal ROS 2 install all paths
# exist and nothing changes.

function(_walker_fix_wheel_include_dirs)
  get_directory_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" IMPORTED_TARGETS)
  if(NOT _targets)
    return()
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c "import numpy; print(numpy.get_include())"
    OUTPUT_VARIABLE _numpy_inc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  foreach(_t IN LISTS _targets)
    get_target_property(_dirs ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_new "")
    set(_changed FALSE)
    foreach(_d IN LISTS _dirs)
      if(_d MATCHES "^\\$<" OR EXISTS "${_d}")
        list(APPEND _new "${_d}")
      elseif(_d MATCHES "numpy")
        list(APPEND _new "${_numpy_inc}")
        set(_changed TRUE)
      else()
        list(APPEND _new ${Python3_INCLUDE_DIRS})
        set(_changed TRUE)
      endif()
    endforeach()
    if(_changed)
      list(REMOVE_DUPLICATES _new)
      set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_new}")
    endif()
  endforeach()
endfunction()

cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _walker_fix_wheel_include_dirs)
