# Tests mirror src/: tests/<dir>/<name>_test.cpp is one GoogleTest executable.
# Files named *_validate.cpp are heavy physics validation: label "validate", run by `make validate`.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/*_validate.cpp)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  get_filename_component(dir ${rel} DIRECTORY)
  set(target "${dir}_${name}")
  string(REPLACE "/" "_" target ${target})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE hardshock_core GTest::gtest_main GTest::gmock)
  target_compile_definitions(${target} PRIVATE HARDSHOCK_BIN="$<TARGET_FILE:hardshock>")
  add_dependencies(${target} hardshock)
  if(name MATCHES "_validate$")
    gtest_discover_tests(${target} PROPERTIES LABELS validate DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${target} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The figure scripts (matplotlib, /usr/bin/python3) on a tiny run: every PNG/PDF is produced.
# TIMEOUTs here are hang guards, far above the run time on a slow or loaded machine: this one
# took 48 s of CPU but 6 min of wall time on 2 cores under a load of 12 (a property TIMEOUT also
# overrides ctest --timeout, so it must cover the ASan build too).
# The theory figures use the Python module of this build (build/python) when it is built: after
# the fixture that builds it (python/CMakeLists.txt; none when the module is skipped), so that no
# script imports it while that test links it again (they found no module, or a stale one).
add_test(NAME python_figures COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/run_tests.sh $<TARGET_FILE:hardshock>)
set_tests_properties(python_figures PROPERTIES LABELS unit TIMEOUT 3600
                     FIXTURES_REQUIRED hardshock_python)

# Two MPI ranks = one process (CI runs it with mpirun --allow-run-as-root --oversubscribe -np 2).
if(MPI_CXX_FOUND)
  add_test(NAME mpi_two_ranks COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/parallel_mpi_test.sh $<TARGET_FILE:hardshock>)
  set_tests_properties(mpi_two_ranks PROPERTIES LABELS unit TIMEOUT 1800)  # 14 s under load
  if(HARDSHOCK_SANITIZE)
    # OpenMPI keeps allocations of its dlopen'ed components past MPI_Finalize, which
    # LeakSanitizer reports as leaks of unknown modules (nothing of ours). Leak checking stays
    # on in every other test; ASan's other checks and UBSan stay on here.
    set_tests_properties(mpi_two_ranks PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

# The sources follow the pinned .clang-format (clang-format 14, as on CI's machine); `make format`
# fixes them. Skipped (not failed) where that clang-format is not installed.
find_program(HARDSHOCK_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(HARDSHOCK_CLANG_FORMAT)
  add_test(NAME source_format
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${HARDSHOCK_CLANG_FORMAT}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(source_format PROPERTIES LABELS unit TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
