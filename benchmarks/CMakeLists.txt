find_package(benchmark REQUIRED)

# One executable per group of modules; run them with --benchmark_counters_tabular=true.
function(lubdyn_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark_main lubdyn_warnings ${B_LIBS})
endfunction()

lubdyn_benchmark(bench_foundation
  SOURCES neighbors/bench_pair_list.cpp init/bench_random_bidisperse.cpp
  LIBS lubdyn::lubdyn)

if(TARGET lubdyn::cholmod)
  lubdyn_benchmark(bench_hydro
    SOURCES hydro/bench_assembly.cpp solver/bench_cholmod.cpp
    LIBS lubdyn::lubdyn lubdyn::cholmod)

  lubdyn_benchmark(bench_simulation
    SOURCES simulation/bench_step.cpp simulation/bench_large.cpp io/bench_trajectory.cpp
    LIBS lubdyn::lubdyn lubdyn::cholmod lubdyn::iterative lubdyn::io)
  if(TARGET lubdyn::petsc)
    target_link_libraries(bench_simulation PRIVATE lubdyn::petsc)
  endif()
endif()
