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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
endfunction()

occamview_test(core_test core/ply_io_test.cpp core/pose_test.cpp core/camera_test.cpp core/png_io_test.cpp)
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
occamview_test(mapper_test INTEGRATION splat/mapper_test.cpp)
target_link_libraries(mapper_test PRIVATE occamview_splat)
occamview_test(nbv_test nbv/nbv_test.cpp)
target_link_libraries(nbv_test PRIVATE occamview_nbv occamview_selection)
occamview_test(eval_test eval/eval_test.cpp)
target_link_libraries(eval_test PRIVATE occamview_eval)
