function(suspflow_bench name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE suspflow_simulation benchmark::benchmark)
    # Smoke test: keeps every benchmark compiling and running; never asserts on time.
    add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.01 "--benchmark_filter=[/:]500(/|$)")
    set_tests_properties(${name}_smoke PROPERTIES LABELS bench TIMEOUT 300)
endfunction()

suspflow_bench(neighbours_bench neighbours_bench.cpp)
suspflow_bench(step_bench step_bench.cpp)
suspflow_bench(solver_bench solver_bench.cpp)
suspflow_bench(checkpoint_bench checkpoint_bench.cpp)
suspflow_bench(brownian_bench brownian_bench.cpp)
