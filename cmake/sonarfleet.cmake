# Small helpers shared by every directory. Files get roles by name:
#   foo_test.cc  -> a GoogleTest executable registered with CTest
#   foo_main.cc  -> an executable in build/bin named foo with '_' turned into '-'
#   anything else *.cc -> part of the directory's library

function(sf_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endfunction()

# A library's sources are compiled in batches of 8 per translation unit (a unity build):
# the headers (Eigen, OpenCV, the standard library) are parsed once per batch, which
# takes minutes off a build from scratch. The price: file-local names (anonymous
# namespaces) must be unique within a library. -DSONARFLEET_UNITY_BUILD=OFF compiles
# file by file.
option(SONARFLEET_UNITY_BUILD "Compile each library in batches of source files" ON)

# The recorded real data (../shared/data: CARMEN logs, UCI sonar readings) the tests, benches
# and evaluations read. Looked for beside the checkout; a clone made elsewhere finds it beside
# the repository it was cloned from; -DSONARFLEET_SHARED_DATA_DIR=... (or the environment
# variable of that name) says where it is. Tests that need it fail, naming the path, when it
# is not there.
# Found again at every configure (scripts/lib/shared_data_dir.sh, as scripts/eval finds it),
# unless the cache variable is set (-D): then that.
set(SONARFLEET_SHARED_DATA_DIR "" CACHE PATH "The recorded real data (empty: found as scripts/eval finds it)")
if(SONARFLEET_SHARED_DATA_DIR)
  set(SF_SHARED_DATA "${SONARFLEET_SHARED_DATA_DIR}")
else()
  execute_process(COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/lib/shared_data_dir.sh" "${PROJECT_SOURCE_DIR}"
                  OUTPUT_VARIABLE SF_SHARED_DATA OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
message(STATUS "sonarfleet: real data from ${SF_SHARED_DATA}")

# GoogleTest and the standard headers, precompiled once for all the test files (each test
# target reuses it, so they must all be compiled with the same flags as this one).
set(SF_TEST_DEFINITIONS
  SONARFLEET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SONARFLEET_SHARED_DATA_DIR="${SF_SHARED_DATA}")
add_library(sf_test_pch OBJECT ${CMAKE_CURRENT_LIST_DIR}/test_pch.cc)
target_link_libraries(sf_test_pch PRIVATE GTest::gtest)
target_compile_definitions(sf_test_pch PRIVATE ${SF_TEST_DEFINITIONS})
# The code under test is the library's, built -O3; -O1 halves the build time of the test
# files themselves (GoogleTest's macros are slow to optimize). The last -O wins.
# -pthread (_REENTRANT) as LCM's compile flags give the tests that use it: the header is
# only used where the macros match.
target_compile_options(sf_test_pch PRIVATE -O1 -pthread -Winvalid-pch)
sf_warnings(sf_test_pch)
target_precompile_headers(sf_test_pch PRIVATE <gtest/gtest.h> <algorithm> <cmath> <map> <memory> <string> <vector>)

# sf_library(NAME <lib> DIRS <dir>... [DEPS <targets>...] [NO_UNITY])
# Builds one static library from the non-test, non-main sources under DIRS and one
# test executable per *_test.cc found there. NO_UNITY: file by file (see above).
function(sf_library)
  cmake_parse_arguments(A "NO_UNITY" "NAME" "DIRS;DEPS;TEST_DEPS" ${ARGN})
  set(srcs)
  set(tests)
  foreach(dir ${A_DIRS})
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc)
    foreach(f ${found})
      if(f MATCHES "_test\\.cc$")
        list(APPEND tests ${f})
      elseif(NOT f MATCHES "_main\\.cc$")
        list(APPEND srcs ${f})
      endif()
    endforeach()
  endforeach()
  add_library(${A_NAME} STATIC ${srcs})
  target_include_directories(${A_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${A_NAME} PUBLIC ${A_DEPS})
  sf_warnings(${A_NAME})
  if(SONARFLEET_UNITY_BUILD AND NOT A_NO_UNITY)
    set_target_properties(${A_NAME} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  foreach(t ${tests})
    get_filename_component(tname ${t} NAME_WE)
    add_executable(${tname} ${t})
    set_target_properties(${tname} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    target_link_libraries(${tname} PRIVATE ${A_NAME} ${A_TEST_DEPS} GTest::gtest_main)
    target_compile_definitions(${tname} PRIVATE ${SF_TEST_DEFINITIONS})
    sf_warnings(${tname})
    target_compile_options(${tname} PRIVATE -O1 -pthread -Winvalid-pch)
    target_precompile_headers(${tname} REUSE_FROM sf_test_pch)
    gtest_discover_tests(${tname} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  endforeach()
endfunction()

# sf_executables(DIR <dir> DEPS <targets>...): one executable per *_main.cc in DIR.
function(sf_executables)
  cmake_parse_arguments(A "" "DIR" "DEPS" ${ARGN})
  file(GLOB mains CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${A_DIR}/*_main.cc)
  foreach(m ${mains})
    get_filename_component(base ${m} NAME_WE)
    string(REGEX REPLACE "_main$" "" exe ${base})
    string(REPLACE "_" "-" exe ${exe})
    add_executable(${exe} ${m})
    target_link_libraries(${exe} PRIVATE ${A_DEPS})
    target_compile_definitions(${exe} PRIVATE SONARFLEET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    sf_warnings(${exe})
  endforeach()
endfunction()
