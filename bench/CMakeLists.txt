file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rinskit rinskit_io benchmark::benchmark benchmark::benchmark_main)
  rinskit_warnings(${name})
endforeach()
# The calibration requests (pipeline/calibration_request.hpp) of the in-service benchmark.
target_link_libraries(sea_calibration_bench PRIVATE rinskit_pipeline)
# The navigation Monte Carlo (pipeline::run_simulation_seeds).
target_link_libraries(navigation_mc_bench PRIVATE rinskit_pipeline)

# Long perfect-IMU accuracy runs of the strapdown navigator (run by hand, see docs/navigation.md).
add_executable(strapdown_accuracy ${CMAKE_CURRENT_SOURCE_DIR}/strapdown_accuracy.cpp)
target_link_libraries(strapdown_accuracy PRIVATE rinskit rinskit_io)
rinskit_warnings(strapdown_accuracy)

# The C++ baseline of bench/binding_overhead.py (the Python binding's overhead).
add_executable(sim_nav_baseline ${CMAKE_CURRENT_SOURCE_DIR}/sim_nav_baseline.cpp)
target_link_libraries(sim_nav_baseline PRIVATE rinskit rinskit_io)
rinskit_warnings(sim_nav_baseline)
