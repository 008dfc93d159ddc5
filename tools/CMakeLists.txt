if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pev-sim/main.cpp)
  add_executable(pev-sim pev-sim/main.cpp)
  target_link_libraries(pev-sim PRIVATE pevsched_sim CLI11::CLI11)
  target_compile_definitions(pev-sim PRIVATE PEV_PLOT_PYTHON="${PEV_PLOT_PYTHON}"
                             PEV_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plots/plot_sim.py")
endif()

# Google Benchmark binaries: built, never run by ctest.
file(GLOB PEV_BENCHES CONFIGURE_DEPENDS bench/*_bench.cpp)
foreach(src ${PEV_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pevsched_core pevsched_centralised benchmark::benchmark)
endforeach()
