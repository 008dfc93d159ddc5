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

# docs/testing.md "Fuzzing and sanitizers". PEV_SANITIZE: the whole build (libraries, services, tools,
# tests) under ASan + UBSan, UBSan halting on its first finding (-fno-sanitize-recover).
# PEV_FUZZ (clang only): the libraries instrumented for libFuzzer plus ASan + UBSan, and only
# the harnesses of test/fuzz, each run briefly by ctest.
option(PEV_SANITIZE "build everything with -fsanitize=address,undefined" OFF)
option(PEV_FUZZ "build the libFuzzer harnesses of test/fuzz (needs clang)" OFF)
set(PEV_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
if(PEV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PEV_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(${PEV_SANITIZER_FLAGS} -fsanitize=fuzzer-no-link -g)
  add_link_options(-fsanitize=address,undefined)
elseif(PEV_SANITIZE)
  add_compile_options(${PEV_SANITIZER_FLAGS} -g)
  add_link_options(-fsanitize=address,undefined)
  # Tests that size timeouts by the machine's speed read PEV_TIME_SCALE (test/CMakeLists.txt).
  add_compile_definitions(PEV_SANITIZE=1)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
# pev-charger's WebSocket server (Boost.Beast/Asio, header-only) and its TLS.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)

# Debian's Ipopt 3.11 ships only a pkg-config file; its headers need HAVE_CSTDDEF and are
# included as SYSTEM so their warnings do not drown ours.
pkg_check_modules(IPOPT REQUIRED ipopt)
add_library(ipopt_system INTERFACE)
target_include_directories(ipopt_system SYSTEM INTERFACE /usr/include/coin ${IPOPT_INCLUDE_DIRS})
target_compile_definitions(ipopt_system INTERFACE HAVE_CSTDDEF)
target_link_libraries(ipopt_system INTERFACE ${IPOPT_LINK_LIBRARIES})

# libsodium (message authentication, docs/security.md "Security"): Debian ships only a pkg-config file.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
# Plots need Debian's matplotlib, which lives in the system interpreter, not in a pyenv one.
find_program(PEV_PLOT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PEV_PLOT_PYTHON)
  set(PEV_PLOT_PYTHON ${Python3_EXECUTABLE})
endif()

# LCM (Debian 1.3.1 has no CMake package). The msgs/*.lcm types are generated at build time into
# the build tree, never committed. liblcm.so carries its own glib dependency, so -llcm suffices.
find_program(LCM_GEN lcm-gen REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_package(Threads REQUIRED)
add_library(lcm_system INTERFACE)
target_include_directories(lcm_system SYSTEM INTERFACE ${LCM_INCLUDE_DIR})
target_link_libraries(lcm_system INTERFACE ${LCM_LIBRARY} Threads::Threads)

file(GLOB PEV_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/msgs/*.lcm)
set(PEV_MSGS_DIR ${CMAKE_BINARY_DIR}/msgs)
set(PEV_MSGS_HEADERS)
foreach(lcm_file ${PEV_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND PEV_MSGS_HEADERS ${PEV_MSGS_DIR}/pev/${type_name}.hpp)
endforeach()
# --cpp-std=c++11 makes the constants constexpr (implicitly inline), so odr-using them links.
add_custom_command(
  OUTPUT ${PEV_MSGS_HEADERS}
  COMMAND ${LCM_GEN} --cpp --cpp-std=c++11 --cpp-hpath ${PEV_MSGS_DIR} ${PEV_LCM_FILES}
  DEPENDS ${PEV_LCM_FILES}
  COMMENT "lcm-gen --cpp msgs/*.lcm"
  VERBATIM)
# The layout of every type as lcm-gen parsed it, for transport/message_layout.cpp.
add_custom_command(
  OUTPUT ${PEV_MSGS_DIR}/pev/lcm_layout.inc
  COMMAND ${CMAKE_COMMAND} -DLCM_GEN=${LCM_GEN} -DOUT=${PEV_MSGS_DIR}/pev/lcm_layout.inc
          "-DFILES=${PEV_LCM_FILES}" -P ${CMAKE_SOURCE_DIR}/tools/cmake/lcm_layout.cmake
  DEPENDS ${PEV_LCM_FILES} ${CMAKE_SOURCE_DIR}/tools/cmake/lcm_layout.cmake
  COMMENT "lcm-gen -d msgs/*.lcm -> pev/lcm_layout.inc"
  VERBATIM)
add_custom_target(pev_msgs_gen DEPENDS ${PEV_MSGS_HEADERS} ${PEV_MSGS_DIR}/pev/lcm_layout.inc)
# Consumers: #include "pev/gradient_t.hpp". SYSTEM keeps generated code out of our warnings.
add_library(pev_msgs INTERFACE)
target_include_directories(pev_msgs SYSTEM INTERFACE ${PEV_MSGS_DIR})
target_link_libraries(pev_msgs INTERFACE lcm_system)
add_dependencies(pev_msgs pev_msgs_gen)

# The Python package of the types (docs/logging.md "Python"), rebuilt from scratch when a .lcm file
# changes: lcm-gen -p only ever adds imports to an existing __init__.py, so a renamed type would
# leave a stale one behind.
set(PEV_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(PEV_PYTHON_SOURCES ${PEV_PYTHON_DIR}/pev/__init__.py)
foreach(lcm_file ${PEV_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND PEV_PYTHON_SOURCES ${PEV_PYTHON_DIR}/pev/${type_name}.py)
endforeach()
add_custom_command(
  OUTPUT ${PEV_PYTHON_SOURCES}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${PEV_PYTHON_DIR}/pev
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PEV_PYTHON_DIR}
  COMMAND ${LCM_GEN} --python --ppath ${PEV_PYTHON_DIR} ${PEV_LCM_FILES}
  DEPENDS ${PEV_LCM_FILES}
  COMMENT "lcm-gen --python msgs/*.lcm -> python/pev"
  VERBATIM)
add_custom_target(pev_python ALL DEPENDS ${PEV_PYTHON_SOURCES})

# Java classes of the types, so the stock lcm-spy can decode our channels (see docs/fleet.md "LCM transport").
find_program(JAVAC_EXECUTABLE javac)
find_program(JAR_EXECUTABLE jar)
set(LCM_JAR /usr/share/java/lcm.jar CACHE FILEPATH "lcm.jar (liblcm-java), for bin/pev_types.jar")
if(NOT PEV_FUZZ AND JAVAC_EXECUTABLE AND JAR_EXECUTABLE AND EXISTS ${LCM_JAR})
  set(PEV_JAVA_DIR ${CMAKE_BINARY_DIR}/msgs-java)
  set(PEV_TYPES_JAR ${CMAKE_BINARY_DIR}/bin/pev_types.jar)
  set(PEV_JAVA_SOURCES)
  foreach(lcm_file ${PEV_LCM_FILES})
    get_filename_component(type_name ${lcm_file} NAME_WE)
    list(APPEND PEV_JAVA_SOURCES ${PEV_JAVA_DIR}/src/pev/${type_name}.java)
  endforeach()
  add_custom_command(
    OUTPUT ${PEV_TYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${PEV_JAVA_DIR}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PEV_JAVA_DIR}/src ${PEV_JAVA_DIR}/classes
            ${CMAKE_BINARY_DIR}/bin
    COMMAND ${LCM_GEN} --java --jpath ${PEV_JAVA_DIR}/src ${PEV_LCM_FILES}
    COMMAND ${JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${PEV_JAVA_DIR}/classes ${PEV_JAVA_SOURCES}
    COMMAND ${JAR_EXECUTABLE} cf ${PEV_TYPES_JAR} -C ${PEV_JAVA_DIR}/classes .
    DEPENDS ${PEV_LCM_FILES}
    COMMENT "lcm-gen --java msgs/*.lcm -> bin/pev_types.jar"
    VERBATIM)
  add_custom_target(pev_types_jar ALL DEPENDS ${PEV_TYPES_JAR})
else()
  message(STATUS "javac, jar or ${LCM_JAR} missing: bin/pev_types.jar (for lcm-spy) is not built")
endif()

enable_testing()
include(GoogleTest)

add_subdirectory(src)
if(PEV_FUZZ)
  add_subdirectory(test/fuzz)
else()
  add_subdirectory(services)
  add_subdirectory(tools)
  add_subdirectory(test)
endif()
