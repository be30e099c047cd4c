cmake_minimum_required(VERSION 3.20)
project(demmat VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEMMAT_NATIVE "Optimise for the build machine (-march=native); off keeps binaries portable" OFF)
option(DEMMAT_TESTS "Build the test suite" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(DEMMAT_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(OpenMP REQUIRED)

file(GLOB_RECURSE DEMMAT_SOURCES CONFIGURE_DEPENDS src/demmat/*.cpp)
add_library(demmat_engine ${DEMMAT_SOURCES})
target_include_directories(demmat_engine PUBLIC src)
target_compile_definitions(demmat_engine PUBLIC DEMMAT_VERSION="${PROJECT_VERSION}")
target_link_libraries(demmat_engine PUBLIC fmt::fmt tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX)

add_executable(demmat app/main.cpp app/validate_command.cpp app/run_command.cpp)
target_include_directories(demmat PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(demmat PRIVATE demmat_engine CLI11::CLI11)
set_target_properties(demmat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(DEMMAT_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
