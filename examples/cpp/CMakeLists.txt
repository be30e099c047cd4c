# An out-of-tree driver of the installed engine (docs/library.md):
#   cmake --install build --prefix /tmp/demmat-prefix
#   cmake -S examples/cpp -B /tmp/driver -DCMAKE_PREFIX_PATH=/tmp/demmat-prefix
#   cmake --build /tmp/driver && /tmp/driver/bouncing_sphere && /tmp/driver/run_scenario examples/keel.toml
cmake_minimum_required(VERSION 3.20)
project(demmat_driver LANGUAGES CXX)
find_package(demmat 0.1 REQUIRED)
add_executable(bouncing_sphere bouncing_sphere.cpp)
target_link_libraries(bouncing_sphere PRIVATE demmat::engine)
add_executable(run_scenario run_scenario.cpp)
target_link_libraries(run_scenario PRIVATE demmat::engine)
