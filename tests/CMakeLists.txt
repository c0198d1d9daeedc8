include(GoogleTest)

add_library(occamview_test_utils INTERFACE)
target_include_directories(occamview_test_utils INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(occamview_test_utils INTERFACE
  OCCAMVIEW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# occamview_test(name [INTEGRATION] sources...): INTEGRATION tests are labelled "integration" and
# left out of the sanitizer pass (scripts/test runs it with -L unit).
function(occamview_test name)
  set(label unit)
  if(ARGV1 STREQUAL "INTEGRATION")
    set(label integration)
    list(REMOVE_AT ARGN 0)
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE occamview_sim occamview_test_utils GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  occamview_warnings(${name})
  # A GTEST_SKIP is reported by ctest as skipped, not passed (scripts/test fails on one where
  # the data is present).
  # The evaluation cache of the tests' episodes in the build tree, never the user's.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label}
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                       ENVIRONMENT "XDG_CACHE_HOME=${PROJECT_BINARY_DIR}/test-cache")
endfunction()

occamview_test(core_test core/ply_io_test.cpp core/pose_test.cpp core/camera_test.cpp core/png_io_test.cpp
               core/sha256_test.cpp)
occamview_test(scene_test scene/scene_io_test.cpp scene/polygon2d_test.cpp
               scene/obj_model_test.cpp scene/dataset_loaders_test.cpp scene/primitives_test.cpp)
occamview_test(sh3d_test scene/sh3d_importer_test.cpp scene/sh3d_home_test.cpp)
occamview_test(sim_test sim/raycaster_test.cpp sim/simulator_test.cpp)
occamview_test(occupancy_test occupancy/occupancy_test.cpp occupancy/ray_query_test.cpp)
target_link_libraries(occupancy_test PRIVATE occamview_occupancy)
occamview_test(planning_test planning/planning_test.cpp)
target_link_libraries(planning_test PRIVATE occamview_planning)
occamview_test(planning_studio_test INTEGRATION planning/planning_studio_test.cpp)
target_link_libraries(planning_studio_test PRIVATE occamview_planning)
occamview_test(splat_test splat/rasterizer_test.cpp splat/gaussian_map_test.cpp splat/adam_test.cpp)
target_link_libraries(splat_test PRIVATE occamview_splat)
# The rasteriser's float kernels exist at two SIMD levels chosen at run time; on an AVX-512
# machine the discovered tests run the AVX-512 build, so the whole suite runs again on the
# baseline (AVX2) build as one more test.
add_test(NAME splat_test.avx2 COMMAND splat_test --gtest_brief=1)
set_tests_properties(splat_test.avx2 PROPERTIES ENVIRONMENT OCCAMVIEW_SIMD=avx2 LABELS unit)
occamview_test(mapper_test INTEGRATION splat/mapper_test.cpp)
target_link_libraries(mapper_test PRIVATE occamview_splat)
occamview_test(nbv_test nbv/nbv_test.cpp)
target_link_libraries(nbv_test PRIVATE occamview_nbv occamview_selection)
occamview_test(eval_test eval/eval_test.cpp eval/eval_cache_test.cpp eval/metrics_json_test.cpp eval/nearest_grid_test.cpp)
target_link_libraries(eval_test PRIVATE occamview_eval)
target_include_directories(eval_test PRIVATE ${PROJECT_SOURCE_DIR}/src/eval)  # the nearest-neighbour grid
occamview_test(episode_config_test episode/episode_config_test.cpp)
target_link_libraries(episode_config_test PRIVATE occamview_episode)
occamview_test(recording_test episode/recording_test.cpp)
target_link_libraries(recording_test PRIVATE occamview_episode)
occamview_test(episode_test INTEGRATION episode/episode_test.cpp)
target_link_libraries(episode_test PRIVATE occamview_episode)
occamview_test(episode_scenes_test INTEGRATION episode/episode_scenes_test.cpp)
target_link_libraries(episode_scenes_test PRIVATE occamview_episode)
occamview_test(selection_test selection/occamview_selector_test.cpp selection/baseline_selectors_test.cpp)
target_link_libraries(selection_test PRIVATE occamview_selection occamview_planning)
# The selector's grown tests have an AVX2 and an AVX-512 kernel: the suite again on the baseline.
add_test(NAME selection_test.avx2 COMMAND selection_test --gtest_brief=1)
set_tests_properties(selection_test.avx2 PROPERTIES ENVIRONMENT OCCAMVIEW_SIMD=avx2 LABELS unit)
occamview_test(objects_test objects/objects_test.cpp)
target_link_libraries(objects_test PRIVATE occamview_objects)
occamview_test(segments_test objects/segments_test.cpp)
target_link_libraries(segments_test PRIVATE occamview_objects)
# Compared with percentiles3 bit for bit: no contraction here either (src/CMakeLists.txt).
set_source_files_properties(objects/objects_test.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
occamview_test(experiment_unit_test experiment/statistics_protocol_test.cpp)
target_link_libraries(experiment_unit_test PRIVATE occamview_experiment)
target_compile_definitions(experiment_unit_test PRIVATE OCCAMVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(experiment_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)  # the report's internals
pkg_check_modules(TEST_CAIRO REQUIRED IMPORTED_TARGET cairo)  # report_data.h draws with it
target_link_libraries(experiment_unit_test PRIVATE PkgConfig::TEST_CAIRO)
occamview_test(experiment_test INTEGRATION experiment/experiment_test.cpp)
target_link_libraries(experiment_test PRIVATE occamview_experiment)
target_compile_definitions(experiment_test PRIVATE OCCAMVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(experiment_test PRIVATE OCCAMVIEW_CLI="$<TARGET_FILE:occamview>")
add_dependencies(experiment_test occamview)
if(OCCAMVIEW_MPIEXEC)
  target_compile_definitions(experiment_test PRIVATE OCCAMVIEW_MPIEXEC="${OCCAMVIEW_MPIEXEC}")
endif()
occamview_test(viewer_export_test experiment/viewer_export_test.cpp)
target_link_libraries(viewer_export_test PRIVATE occamview_experiment)
# The CLI on bad input, run as a user runs it (the real binary, under `timeout`).
occamview_test(cli_test INTEGRATION apps/cli_test.cpp)
target_compile_definitions(cli_test PRIVATE OCCAMVIEW_CLI="$<TARGET_FILE:occamview>" OCCAMVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test occamview)
