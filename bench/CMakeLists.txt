# Google Benchmark programs, one per hot path. Each prints Google Benchmark's table and,
# as its LAST line, one JSON object with the figures scripts/eval reports.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(b ${benches})
  get_filename_component(name ${b} NAME_WE)
  add_executable(${name} ${b} bench_json.cc)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  target_link_libraries(${name} PRIVATE sonarfleet_sim sonarfleet_bridge benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE SONARFLEET_SHARED_DATA_DIR="${SF_SHARED_DATA}")
  sf_warnings(${name})
endforeach()

# bench_json's own unit test (median over repetitions).
add_executable(bench_json_test bench_json_test.cc bench_json.cc)
set_target_properties(bench_json_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(bench_json_test PRIVATE benchmark::benchmark GTest::gtest_main)
target_include_directories(bench_json_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
sf_warnings(bench_json_test)
gtest_discover_tests(bench_json_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
