add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE occamview_sim benchmark::benchmark)
occamview_warnings(sim_bench)
