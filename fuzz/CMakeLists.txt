# libFuzzer targets for every parser of outside input (scripts/fuzz builds and runs them; corpora
# under fuzz/corpus/<target>/). Built only with -DOCCAMVIEW_FUZZ=ON and clang.
set(OCCAMVIEW_FUZZ_TARGETS fuzz_ply fuzz_scene_dir fuzz_config fuzz_protocol fuzz_planning_dump fuzz_sh3d_xml fuzz_zip
    fuzz_detector_reply fuzz_tum fuzz_eval_cache)
foreach(t ${OCCAMVIEW_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_ply PRIVATE occamview_scene)
target_link_libraries(fuzz_scene_dir PRIVATE occamview_scene)
target_link_libraries(fuzz_config PRIVATE occamview_episode)
target_link_libraries(fuzz_protocol PRIVATE occamview_experiment)
target_link_libraries(fuzz_planning_dump PRIVATE occamview_episode)
target_link_libraries(fuzz_sh3d_xml PRIVATE occamview_scene)
target_link_libraries(fuzz_zip PRIVATE occamview_scene)
target_link_libraries(fuzz_detector_reply PRIVATE occamview_objects)
target_link_libraries(fuzz_tum PRIVATE occamview_core)
target_link_libraries(fuzz_eval_cache PRIVATE occamview_eval)
add_custom_target(fuzz_all DEPENDS ${OCCAMVIEW_FUZZ_TARGETS})
