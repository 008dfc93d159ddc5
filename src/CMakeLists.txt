# Maths library: no LCM, no files, no clock.
file(GLOB_RECURSE PEV_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(pevsched_core STATIC ${PEV_CORE_SOURCES})
target_include_directories(pevsched_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_core PUBLIC Eigen3::Eigen)

# Centralised benchmark: the same problem as a QP, solved by Ipopt.
file(GLOB_RECURSE PEV_CENTRALISED_SOURCES CONFIGURE_DEPENDS centralised/*.cpp)
add_library(pevsched_centralised STATIC ${PEV_CENTRALISED_SOURCES})
target_link_libraries(pevsched_centralised PUBLIC pevsched_core PRIVATE ipopt_system)

# Config: YAML to options structs, with file/line/key errors.
file(GLOB_RECURSE PEV_CONFIG_SOURCES CONFIGURE_DEPENDS config/*.cpp)
add_library(pevsched_config STATIC ${PEV_CONFIG_SOURCES})
target_link_libraries(pevsched_config PUBLIC pevsched_core yaml-cpp fmt::fmt)

# Files written atomically (temp file, fsync, rename) and staged output directories.
add_library(pevsched_io STATIC io/output_dir.cpp)
target_include_directories(pevsched_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_io PUBLIC fmt::fmt)

# Simulator: experiments in one process, with their outputs.
file(GLOB_RECURSE PEV_SIM_SOURCES CONFIGURE_DEPENDS sim/*.cpp)
add_library(pevsched_sim STATIC ${PEV_SIM_SOURCES})
target_link_libraries(pevsched_sim PUBLIC pevsched_core pevsched_centralised pevsched_config pevsched_io
                      nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog)
