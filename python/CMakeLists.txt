# The Python module `hardshock` (pybind11): the compiled part `hardshock._core` (bindings/*.cpp,
# linked with hardshock_core) and the pure-Python package (hardshock/*.py), assembled in
# build/python/hardshock/ so that `PYTHONPATH=build/python /usr/bin/python3 -c "import hardshock"`
# works. Not part of `make build` (EXCLUDE_FROM_ALL): `make python` (target hardshock_python)
# builds it, and the ctest fixture python_module builds it before the Python tests.
# Optional: skipped, with a message, without pybind11 (Debian pybind11-dev, python3-dev) or
# under the sanitizers (an ASan library cannot be loaded into a plain interpreter).
set(HARDSHOCK_PYTHON_EXE /usr/bin/python3 CACHE FILEPATH
    "Interpreter the Python module is built for and tested with (Debian's, which sees Debian's numpy)")
# Skipped: a target of the same name that only says why, so `make python` still works.
macro(hardshock_python_skip why)
  message(STATUS "hardshock Python module: skipped (${why})")
  add_custom_target(hardshock_python COMMAND ${CMAKE_COMMAND} -E echo
                                             "hardshock Python module: skipped (${why})" VERBATIM)
  return()
endmacro()
if(HARDSHOCK_SANITIZE)
  hardshock_python_skip("HARDSHOCK_SANITIZE: an ASan library cannot load into ${HARDSHOCK_PYTHON_EXE}")
endif()
if(NOT EXISTS ${HARDSHOCK_PYTHON_EXE})
  hardshock_python_skip("no ${HARDSHOCK_PYTHON_EXE}")
endif()
set(Python_EXECUTABLE ${HARDSHOCK_PYTHON_EXE})
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  hardshock_python_skip("needs pybind11-dev and python3-dev; scripts/install-deps.sh installs them")
endif()
message(STATUS "hardshock Python module: `make python` builds it into ${CMAKE_BINARY_DIR}/python")

set(HARDSHOCK_PYDIR ${CMAKE_BINARY_DIR}/python/hardshock)
file(GLOB HARDSHOCK_PY_BINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
# The extension is linked in python-link/ (not importable) and then put in place by rename, so
# that the file a process imports is never written while it is loaded: a process that imports
# the module while it is rebuilt (a figure script, a notebook) gets the old module or the new
# one, whole. pybind11's own extras are not used (NO_EXTRAS) because one of them is a POST_BUILD
# `strip` of the linked file in place: it truncates and rewrites the file (same inode), and the
# kernel then drops even the private, relocated pages of every process that has it loaded, which
# dies with SIGSEGV (at exit, in the final garbage collection, when nothing else touches the
# module). The other extra, LTO, is added back as pybind11 adds it.
pybind11_add_module(hardshock_python_module MODULE NO_EXTRAS ${HARDSHOCK_PY_BINDINGS})
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  target_link_libraries(hardshock_python_module PRIVATE pybind11::lto)
endif()
set_target_properties(hardshock_python_module PROPERTIES OUTPUT_NAME _core EXCLUDE_FROM_ALL ON
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python-link)
target_link_libraries(hardshock_python_module PRIVATE hardshock_core)
get_target_property(HARDSHOCK_PY_SUFFIX hardshock_python_module SUFFIX)
set(HARDSHOCK_PY_MODULE ${HARDSHOCK_PYDIR}/_core${HARDSHOCK_PY_SUFFIX})
# Stripped (as pybind11 does, but into a new file) except in the build types with debug info.
string(TOUPPER "${CMAKE_BUILD_TYPE}" HARDSHOCK_PY_BUILD_TYPE)
if(CMAKE_STRIP AND NOT HARDSHOCK_PY_BUILD_TYPE MATCHES "DEBUG|RELWITHDEBINFO")
  set(HARDSHOCK_PY_PUT ${CMAKE_STRIP} -o ${HARDSHOCK_PY_MODULE}.tmp
                       $<TARGET_FILE:hardshock_python_module>)
else()
  set(HARDSHOCK_PY_PUT ${CMAKE_COMMAND} -E copy $<TARGET_FILE:hardshock_python_module>
                       ${HARDSHOCK_PY_MODULE}.tmp)
endif()
add_custom_command(OUTPUT ${HARDSHOCK_PY_MODULE}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${HARDSHOCK_PYDIR}
                   COMMAND ${HARDSHOCK_PY_PUT}
                   COMMAND ${CMAKE_COMMAND} -E rename ${HARDSHOCK_PY_MODULE}.tmp ${HARDSHOCK_PY_MODULE}
                   DEPENDS hardshock_python_module VERBATIM)
add_custom_target(hardshock_python DEPENDS ${HARDSHOCK_PY_MODULE})

# The pure-Python files, copied beside the extension whenever they change.
file(GLOB HARDSHOCK_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hardshock/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/hardshock/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/hardshock/py.typed)
set(HARDSHOCK_PY_COPIES)
foreach(f ${HARDSHOCK_PY_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${HARDSHOCK_PYDIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f}
                     ${HARDSHOCK_PYDIR}/${name} DEPENDS ${f} VERBATIM)
  list(APPEND HARDSHOCK_PY_COPIES ${HARDSHOCK_PYDIR}/${name})
endforeach()
add_custom_target(hardshock_python_files DEPENDS ${HARDSHOCK_PY_COPIES})
add_dependencies(hardshock_python hardshock_python_files hardshock)

# Tests (label unit): the pytest suite in tests/python and the example notebook, after the
# fixture that builds the module (a no-op when it is up to date).
add_test(NAME python_module COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target
                                    hardshock_python)
set_tests_properties(python_module PROPERTIES LABELS unit FIXTURES_SETUP hardshock_python
                     TIMEOUT 1200)
set(HARDSHOCK_PY_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "HARDSHOCK_BIN=$<TARGET_FILE:hardshock>"
                     "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg")
add_test(NAME python_api
         COMMAND ${HARDSHOCK_PYTHON_EXE} -m pytest -q -p no:cacheprovider
                 ${PROJECT_SOURCE_DIR}/tests/python
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(python_api PROPERTIES LABELS unit FIXTURES_REQUIRED hardshock_python
                     ENVIRONMENT "${HARDSHOCK_PY_ENV}" TIMEOUT 900)
add_test(NAME python_notebook COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/examples/run_notebook.sh
                                      ${CMAKE_CURRENT_SOURCE_DIR}/examples/headline.ipynb)
set_tests_properties(python_notebook PROPERTIES LABELS unit FIXTURES_REQUIRED hardshock_python
                     ENVIRONMENT "${HARDSHOCK_PY_ENV}" TIMEOUT 900)
# The module linked again while processes import it, every 50 ms: each loads it whole and exits 0.
add_test(NAME python_module_rebuild
         COMMAND ${HARDSHOCK_PYTHON_EXE} ${PROJECT_SOURCE_DIR}/tests/python/check_module_rebuild.py
                 ${CMAKE_BINARY_DIR} ${HARDSHOCK_PY_MODULE} $<TARGET_FILE:hardshock_python_module>)
set_tests_properties(python_module_rebuild PROPERTIES LABELS unit FIXTURES_REQUIRED hardshock_python
                     TIMEOUT 1200)
