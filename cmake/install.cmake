# `cmake --install` and the exported package: find_package(OccamView CONFIG) gives the target
# OccamView::occamview, and pkg-config the module `occamview` (docs/extending.md, "Building on an
# installed OccamView").
#
# What is installed (under CMAKE_INSTALL_PREFIX):
#   lib/libOccamView.so       every module and the CLI's commands as one shared library
#   include/occamview/        the public headers (include/ of the source tree; src/ keeps the private ones)
#   bin/occamview             the command line
#   share/occamview/          protocols/*.yaml and viewer/viewer.js (what `occamview view` copies)
#   lib/cmake/OccamView/      OccamViewConfig.cmake, its version file and the exported targets
#   lib/pkgconfig/occamview.pc
#
# One shared library, not the modules' static archives: a program and the plug-ins it loads share
# one copy of each registry (a function-local static of the library), so a strategy registered in
# one is seen by all, and nothing is defined twice (no ODR surprise). Its only public dependencies
# are the ones the public headers include, Eigen and nlohmann_json; everything else (Embree,
# assimp, OpenCV, yaml-cpp, cairo, libpng, libzip, pugixml, OpenMP) is linked privately.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(OCCAMVIEW_LIBRARY_PARTS occamview_cli occamview_experiment occamview_episode occamview_eval occamview_selection
    occamview_objects occamview_nbv occamview_planning occamview_splat occamview_occupancy occamview_sim occamview_scene
    occamview_core)
set(occamview_whole)
foreach(part ${OCCAMVIEW_LIBRARY_PARTS})
  list(APPEND occamview_whole "$<TARGET_FILE:${part}>")
endforeach()
add_library(occamview_library SHARED ${PROJECT_SOURCE_DIR}/cmake/occamview_library.cpp)
set_target_properties(occamview_library PROPERTIES OUTPUT_NAME OccamView EXPORT_NAME occamview VERSION ${PROJECT_VERSION}
                                                   SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# Every object of every part (--whole-archive: the registries' built-ins are reached only through
# the registry functions), then the parts again for their own dependencies.
target_link_libraries(occamview_library PRIVATE -Wl,--whole-archive ${occamview_whole} -Wl,--no-whole-archive
                      ${OCCAMVIEW_LIBRARY_PARTS})
target_link_libraries(occamview_library PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_include_directories(occamview_library PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The ABI of Eigen's fixed-size types depends on the instruction set: users compile as the library did.
target_compile_options(occamview_library INTERFACE -mavx2 -mfma)
target_compile_features(occamview_library INTERFACE cxx_std_20)
add_dependencies(occamview_library ${OCCAMVIEW_LIBRARY_PARTS})
add_library(OccamView::occamview ALIAS occamview_library)

install(TARGETS occamview_library EXPORT OccamViewTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The CLI is linked statically against the parts; its run path (OpenMPI's) is the same built and
# installed, so installing rewrites nothing.
set_target_properties(occamview PROPERTIES BUILD_WITH_INSTALL_RPATH TRUE INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS occamview RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/occamview DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/protocols/ DESTINATION ${CMAKE_INSTALL_DATADIR}/occamview/protocols
        FILES_MATCHING PATTERN "*.yaml")
if(OCCAMVIEW_VIEWER_BUNDLE)
  install(FILES ${OCCAMVIEW_VIEWER_BUNDLE} DESTINATION ${CMAKE_INSTALL_DATADIR}/occamview/viewer)
endif()

install(EXPORT OccamViewTargets NAMESPACE OccamView:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/OccamView)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/OccamViewConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/OccamViewConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/OccamView PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/OccamViewConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/OccamViewConfig.cmake ${PROJECT_BINARY_DIR}/OccamViewConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/OccamView)
configure_file(${PROJECT_SOURCE_DIR}/cmake/occamview.pc.in ${PROJECT_BINARY_DIR}/occamview.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/occamview.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
