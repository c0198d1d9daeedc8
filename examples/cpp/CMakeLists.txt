# A program of its own built on an installed OccamView: a view selector and a detector in this
# project's files, registered by name, and every command of the `occamview` CLI with them present.
#
#   cmake --install build --prefix ~/opt/occamview                  # in the OccamView tree
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=~/opt/occamview
#   cmake --build build-example
#   build-example/my-occamview run --scene S --method frugal -o runs/frugal
#   build-example/my-occamview run --scene S --method occamview --set detector.type=near-depth -o runs/near
cmake_minimum_required(VERSION 3.25)
project(occamview_plugin_example LANGUAGES CXX)

find_package(OccamView 0.1 CONFIG REQUIRED)

add_executable(my-occamview main.cpp plugins.cpp frugal_selector.cpp near_depth_detector.cpp)
target_link_libraries(my-occamview PRIVATE OccamView::occamview)
