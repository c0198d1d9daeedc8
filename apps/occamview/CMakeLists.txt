# The commands as a library (occamview/cli/cli.h: occamview::cli::main), so that a program of its own
# can offer them with its strategies registered; the binary is its main().
add_library(occamview_cli cli.cpp scene_commands.cpp grid_commands.cpp run_commands.cpp detect_commands.cpp
            experiment_commands.cpp)
target_link_libraries(occamview_cli PUBLIC occamview_experiment occamview_episode occamview_sim occamview_planning
                      PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
occamview_warnings(occamview_cli)
add_executable(occamview main.cpp)
target_link_libraries(occamview PRIVATE occamview_cli)
occamview_warnings(occamview)
# MPI mode of `occamview sweep` (OpenMPI from Debian), built when found.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(occamview_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(occamview_cli PRIVATE OCCAMVIEW_HAVE_MPI)
  set(OCCAMVIEW_MPIEXEC "${MPIEXEC_EXECUTABLE}" CACHE INTERNAL "")
else()
  message(STATUS "MPI not found: occamview sweep has no MPI mode")
endif()
# `occamview view` copies the viewer script: building the CLI builds it.
if(TARGET occamview_viewer_bundle)
  add_dependencies(occamview occamview_viewer_bundle)
endif()
