cmake_minimum_required(VERSION 3.25)
project(pevsched VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)

# Debian's Ipopt 3.11 ships only a pkg-config file; its headers need HAVE_CSTDDEF and are
# included as SYSTEM so their warnings do not drown ours.
pkg_check_modules(IPOPT REQUIRED ipopt)
add_library(ipopt_system INTERFACE)
target_include_directories(ipopt_system SYSTEM INTERFACE /usr/include/coin ${IPOPT_INCLUDE_DIRS})
target_compile_definitions(ipopt_system INTERFACE HAVE_CSTDDEF)
target_link_libraries(ipopt_system INTERFACE ${IPOPT_LINK_LIBRARIES})

find_package(Python3 REQUIRED COMPONENTS Interpreter)
# Plots need Debian's matplotlib, which lives in the system interpreter, not in a pyenv one.
find_program(PEV_PLOT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PEV_PLOT_PYTHON)
  set(PEV_PLOT_PYTHON ${Python3_EXECUTABLE})
endif()

enable_testing()
include(GoogleTest)

add_subdirectory(src)
add_subdirectory(tools)
add_subdirectory(test)
