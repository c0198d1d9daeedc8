# One library target per module; arrows point down docs/architecture.md's module table.

add_library(occamview_core
  core/camera.cpp
  core/file_io.cpp
  core/json_io.cpp
  core/memory.cpp
  core/pose.cpp
  core/sha256.cpp
  core/simd.cpp
  core/threads.cpp
  core/trajectory_io.cpp
  core/ply_io.cpp
  core/png_io.cpp
  core/version.cpp)
target_include_directories(occamview_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
set_source_files_properties(core/version.cpp PROPERTIES COMPILE_DEFINITIONS "OCCAMVIEW_VERSION=\"${PROJECT_VERSION}\"")
target_link_libraries(occamview_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE PNG::PNG OpenMP::OpenMP_CXX)
occamview_warnings(occamview_core)

add_library(occamview_scene
  scene/generic_mesh.cpp
  scene/mesh.cpp
  scene/obj_model.cpp
  scene/polygon2d.cpp
  scene/primitives.cpp
  scene/dataset_loaders.cpp
  scene/scene.cpp
  scene/scene_io.cpp
  scene/sh3d_home.cpp
  scene/sh3d_importer.cpp
  scene/sh3d_library.cpp
  scene/sh3d_pieces.cpp
  scene/sh3d_rooms.cpp
  scene/sh3d_walls.cpp
  scene/zip_archive.cpp)
target_link_libraries(occamview_scene PUBLIC occamview_core
  PRIVATE pugixml::pugixml nlohmann_json::nlohmann_json PkgConfig::LIBZIP assimp::assimp)
target_compile_definitions(occamview_scene PRIVATE OCCAMVIEW_DATA_DIR="${OCCAMVIEW_DATA_DIR}")
occamview_warnings(occamview_scene)

add_library(occamview_sim
  sim/raycaster.cpp
  sim/preview.cpp
  sim/simulator.cpp)
target_link_libraries(occamview_sim PUBLIC occamview_scene PRIVATE embree OpenMP::OpenMP_CXX)
occamview_warnings(occamview_sim)

add_library(occamview_occupancy
  occupancy/distance_field.cpp
  occupancy/integrator.cpp
  occupancy/occupancy_grid.cpp
  occupancy/ray_query.cpp)
target_link_libraries(occamview_occupancy PUBLIC occamview_core PRIVATE ZLIB::ZLIB OpenMP::OpenMP_CXX)
occamview_warnings(occamview_occupancy)

add_library(occamview_planning
  planning/astar_planner.cpp
  planning/collision_checker.cpp
  planning/path_planner.cpp
  planning/planner_registry.cpp
  planning/rrt_planner.cpp
  planning/trajectory_smoother.cpp)
target_link_libraries(occamview_planning PUBLIC occamview_occupancy)
occamview_warnings(occamview_planning)

add_library(occamview_splat
  splat/adam.cpp
  splat/gaussian_map.cpp
  splat/loss.cpp
  splat/mapper.cpp
  splat/raster_backward.cpp
  splat/raster_coverage.cpp
  splat/raster_forward.cpp
  splat/raster_projection.cpp
  splat/raster_reference.cpp)
target_link_libraries(occamview_splat PUBLIC occamview_core PRIVATE OpenMP::OpenMP_CXX)
# Lets GCC vectorise the loops over Gaussians and pixels (float->int conversions count as trapping otherwise);
# nothing here relies on floating-point exceptions or errno.
target_compile_options(occamview_splat PRIVATE -fno-trapping-math -fno-math-errno)
occamview_warnings(occamview_splat)
# The pixel kernels' 16-lane vector values live only inside always-inlined code of AVX-512
# functions; GCC's note that passing them by value without AVX-512 would change the ABI is moot.
set_source_files_properties(splat/raster_forward.cpp splat/raster_backward.cpp splat/raster_coverage.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")

add_library(occamview_nbv
  nbv/candidate_pool.cpp
  nbv/info_gain.cpp)
target_link_libraries(occamview_nbv PUBLIC occamview_occupancy occamview_splat PRIVATE OpenMP::OpenMP_CXX)
occamview_warnings(occamview_nbv)

add_library(occamview_objects
  objects/detector.cpp
  objects/detection_score.cpp
  objects/detector_registry.cpp
  objects/external_detector.cpp
  objects/object_memory.cpp
  objects/onnx_detector.cpp
  objects/proxy_localisation.cpp
  objects/segments_detector.cpp
  objects/union_detector.cpp)
target_link_libraries(occamview_objects PUBLIC occamview_occupancy PRIVATE nlohmann_json::nlohmann_json)
occamview_warnings(occamview_objects)
# percentiles3 must equal its definition (tests/objects: a sorted copy) to the last bit, which the
# project-wide -ffp-contract=off guarantees. -fopenmp-simd: its `omp simd` loops (the histogram's range and buckets, the valid-pixel counts).
set_source_files_properties(objects/object_memory.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
# OpenCV DNN for the YOLOX detector (Debian libopencv-dnn-dev; no CMake package without libopencv-dev).
find_path(OPENCV_DNN_INCLUDE_DIR opencv2/dnn.hpp PATH_SUFFIXES opencv4)
find_library(OPENCV_DNN_LIB opencv_dnn)
find_library(OPENCV_IMGPROC_LIB opencv_imgproc)
find_library(OPENCV_CORE_LIB opencv_core)
if(OPENCV_DNN_INCLUDE_DIR AND OPENCV_DNN_LIB AND OPENCV_IMGPROC_LIB AND OPENCV_CORE_LIB)
  target_include_directories(occamview_objects SYSTEM PRIVATE ${OPENCV_DNN_INCLUDE_DIR})
  target_link_libraries(occamview_objects PRIVATE ${OPENCV_DNN_LIB} ${OPENCV_IMGPROC_LIB} ${OPENCV_CORE_LIB})
  target_compile_definitions(occamview_objects PRIVATE OCCAMVIEW_HAVE_OPENCV_DNN)
else()
  message(STATUS "OpenCV DNN not found: the yolox detector is left out")
endif()

add_library(occamview_selection
  selection/ac_only_selector.cpp
  selection/floor_rule.cpp
  selection/nearest_selector.cpp
  selection/occamview_selector.cpp
  selection/proxy_coverage.cpp
  selection/random_selector.cpp
  selection/selector_registry.cpp
  selection/view_selector.cpp)
target_link_libraries(occamview_selection PUBLIC occamview_occupancy occamview_objects PRIVATE OpenMP::OpenMP_CXX)
occamview_warnings(occamview_selection)

find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
add_library(occamview_eval
  eval/eval_cache.cpp
  eval/evaluator.cpp
  eval/metrics_json.cpp
  eval/nearest_grid.cpp)
target_include_directories(occamview_eval SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(occamview_eval PUBLIC occamview_scene occamview_splat PRIVATE occamview_sim OpenMP::OpenMP_CXX)
occamview_warnings(occamview_eval)

# The git revision recorded in every run's config.json, refreshed at each build.
set(OCCAMVIEW_REVISION_CPP ${CMAKE_BINARY_DIR}/generated/git_revision.cpp)
add_custom_target(occamview_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${OCCAMVIEW_REVISION_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${OCCAMVIEW_REVISION_CPP})
find_package(yaml-cpp REQUIRED)
add_library(occamview_episode
  episode/episode.cpp
  episode/config_read.cpp
  episode/config_write.cpp
  episode/episode_config.cpp
  episode/run_outputs.cpp
  episode/planning_dump.cpp
  episode/output_dir.cpp
  episode/planning_log.cpp
  episode/recording.cpp
  episode/replay.cpp
  ${OCCAMVIEW_REVISION_CPP})
add_dependencies(occamview_episode occamview_git_revision)
target_link_libraries(occamview_episode PUBLIC occamview_nbv occamview_selection occamview_eval occamview_planning
  occamview_sim PRIVATE yaml-cpp nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
occamview_warnings(occamview_episode)

pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg)
add_library(occamview_experiment
  experiment/behaviour_analysis.cpp
  experiment/figures.cpp
  experiment/floor_analysis.cpp
  experiment/protocol.cpp
  experiment/report.cpp
  experiment/report_data.cpp
  experiment/report_figures.cpp
  experiment/report_objects.cpp
  experiment/report_table.cpp
  experiment/statistics.cpp
  experiment/step_figure.cpp
  experiment/sweep.cpp
  experiment/viewer_export.cpp)
target_link_libraries(occamview_experiment PUBLIC occamview_episode PRIVATE yaml-cpp nlohmann_json::nlohmann_json PkgConfig::CAIRO)
occamview_warnings(occamview_experiment)

# The browser viewer's script (viewer/src, three.js + Spark, versions in viewer/package-lock.json),
# bundled by esbuild into the build tree when viewer/node_modules is there (scripts/setup runs
# npm ci). Without it `occamview view` says how to get it; nothing else depends on it.
set(OCCAMVIEW_VIEWER_DIR ${PROJECT_SOURCE_DIR}/viewer)
if(EXISTS ${OCCAMVIEW_VIEWER_DIR}/node_modules/.bin/esbuild)
  file(GLOB OCCAMVIEW_VIEWER_SOURCES CONFIGURE_DEPENDS ${OCCAMVIEW_VIEWER_DIR}/src/*.js)
  set(OCCAMVIEW_VIEWER_BUNDLE ${CMAKE_BINARY_DIR}/viewer/viewer.js)
  add_custom_command(OUTPUT ${OCCAMVIEW_VIEWER_BUNDLE}
    COMMAND ${OCCAMVIEW_VIEWER_DIR}/node_modules/.bin/esbuild ${OCCAMVIEW_VIEWER_DIR}/src/main.js --bundle --minify
            --format=iife --target=es2020 --log-level=warning --outfile=${OCCAMVIEW_VIEWER_BUNDLE}
    DEPENDS ${OCCAMVIEW_VIEWER_SOURCES} ${OCCAMVIEW_VIEWER_DIR}/package-lock.json
    COMMENT "Bundling the episode viewer (esbuild)")
  add_custom_target(occamview_viewer_bundle ALL DEPENDS ${OCCAMVIEW_VIEWER_BUNDLE})
  set(OCCAMVIEW_VIEWER_BUNDLE ${OCCAMVIEW_VIEWER_BUNDLE} PARENT_SCOPE)  # installed by cmake/install.cmake
  set_source_files_properties(experiment/viewer_export.cpp PROPERTIES
    COMPILE_DEFINITIONS "OCCAMVIEW_VIEWER_BUNDLE_PATH=\"${OCCAMVIEW_VIEWER_BUNDLE}\"")
else()
  message(STATUS "viewer/node_modules not found (scripts/setup installs it): occamview view is built without its script")
endif()
