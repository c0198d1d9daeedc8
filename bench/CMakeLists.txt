# bench_main.cpp is the main() of every benchmark program.
add_library(occamview_bench_main OBJECT bench_main.cpp)
target_link_libraries(occamview_bench_main PRIVATE occamview_core benchmark::benchmark)

add_executable(sim_bench sim_bench.cpp $<TARGET_OBJECTS:occamview_bench_main>)
target_link_libraries(sim_bench PRIVATE occamview_sim occamview_objects benchmark::benchmark)
occamview_warnings(sim_bench)

add_executable(occupancy_bench occupancy_bench.cpp $<TARGET_OBJECTS:occamview_bench_main>)
target_link_libraries(occupancy_bench PRIVATE occamview_sim occamview_planning benchmark::benchmark)
occamview_warnings(occupancy_bench)
# OctoMap is the reference in this benchmark only; nothing else links it.
find_package(octomap QUIET)
if(octomap_FOUND)
  target_compile_definitions(occupancy_bench PRIVATE OCCAMVIEW_HAVE_OCTOMAP)
  target_include_directories(occupancy_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(occupancy_bench PRIVATE ${OCTOMAP_LIBRARIES})
else()
  message(STATUS "occupancy_bench: OctoMap not found, its comparison is left out")
endif()

add_executable(splat_bench splat_bench.cpp $<TARGET_OBJECTS:occamview_bench_main>)
target_link_libraries(splat_bench PRIVATE occamview_splat occamview_sim benchmark::benchmark)
occamview_warnings(splat_bench)

# Not a Google Benchmark: whole episodes take seconds each; it prints its own table.
add_executable(episode_bench episode_bench.cpp)
target_link_libraries(episode_bench PRIVATE occamview_episode)
occamview_warnings(episode_bench)

# Not a Google Benchmark either: it times selections on dumped planning steps and prints a table.
add_executable(selection_bench selection_bench.cpp)
target_link_libraries(selection_bench PRIVATE occamview_episode)
occamview_warnings(selection_bench)

add_executable(eval_bench eval_bench.cpp $<TARGET_OBJECTS:occamview_bench_main>)
target_link_libraries(eval_bench PRIVATE occamview_eval occamview_sim occamview_splat benchmark::benchmark)
occamview_warnings(eval_bench)
