# Speed lives here, never in the tests. bench/run.sh builds a Release tree and runs everything.
add_executable(bench_overhead bench_overhead.cpp)
target_link_libraries(bench_overhead PRIVATE miso::miso)
target_compile_definitions(bench_overhead PRIVATE
  MISO_BENCH_RESULTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/results"
  MISO_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
if(NOT MSVC)
  target_compile_options(bench_overhead PRIVATE -Wall -Wextra)
endif()

# The other benchmarks also build here (their own scripts compile them directly as well):
# bench_cec <data_dir> (driven by bench/bench_cec.py) and engineering_study [output.md].
add_executable(bench_cec bench_cec.cpp)
target_link_libraries(bench_cec PRIVATE miso::miso)
add_executable(engineering_study engineering_study.cpp)
target_link_libraries(engineering_study PRIVATE miso::miso)
add_executable(bench_nlopt_handoff bench_nlopt_handoff.cpp)
target_link_libraries(bench_nlopt_handoff PRIVATE miso::miso)
