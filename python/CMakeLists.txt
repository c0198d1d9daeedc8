# The Python module `occamview`: a thin pybind11 layer (python/src) over the C++ libraries plus the
# pure-Python package (python/occamview). Both land in ${CMAKE_BINARY_DIR}/python/occamview, which
# is what PYTHONPATH points at (scripts/python does that).
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The interpreter the module is built for (Debian's)")
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pybind11; print(pybind11.get_cmake_dir())"
                OUTPUT_VARIABLE OCCAMVIEW_PYBIND11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE pybind11_rc)
if(NOT pybind11_rc EQUAL 0)
  message(FATAL_ERROR "pybind11 is missing for ${Python_EXECUTABLE}: scripts/setup installs python3-pybind11 "
                      "(or configure with -DOCCAMVIEW_BUILD_PYTHON=OFF)")
endif()
find_package(pybind11 CONFIG REQUIRED PATHS ${OCCAMVIEW_PYBIND11_DIR} NO_DEFAULT_PATH)

set(OCCAMVIEW_PY_DIR ${CMAKE_BINARY_DIR}/python/occamview)
pybind11_add_module(_occamview
  src/module.cpp
  src/convert.cpp
  src/scene_py.cpp
  src/episode_py.cpp
  src/replay_py.cpp
  src/analysis_py.cpp)
target_link_libraries(_occamview PRIVATE occamview_experiment occamview_episode occamview_sim occamview_planning
  nlohmann_json::nlohmann_json)
set_target_properties(_occamview PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${OCCAMVIEW_PY_DIR})
occamview_warnings(_occamview)
# pybind11's headers trip -Wshadow; the module's own code is checked by the same flags otherwise.
target_compile_options(_occamview PRIVATE -Wno-shadow)

file(GLOB OCCAMVIEW_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/occamview/*.py)
foreach(f ${OCCAMVIEW_PY_SOURCES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${OCCAMVIEW_PY_DIR}/${name} COPYONLY)
endforeach()
# The shipped data inside the package, as a wheel has it (occamview.data_dir()): the protocols.
file(GLOB OCCAMVIEW_PROTOCOLS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/protocols/*.yaml)
foreach(f ${OCCAMVIEW_PROTOCOLS})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${OCCAMVIEW_PY_DIR}/share/occamview/protocols/${name} COPYONLY)
endforeach()
