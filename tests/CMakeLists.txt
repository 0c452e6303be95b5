add_library(rinskit_test_support INTERFACE)
target_include_directories(rinskit_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rinskit_test_support INTERFACE GTest::gtest Eigen3::Eigen)
# RINSKIT_SOURCE_DIR and RINSKIT_CLI in every test file, their strings in one small library
# (support/paths.hpp says why).
add_library(rinskit_test_paths STATIC support/paths.cpp)
target_include_directories(rinskit_test_paths PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(rinskit_test_paths PRIVATE cxx_std_20)
target_compile_definitions(rinskit_test_paths PRIVATE RINSKIT_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                      RINSKIT_TEST_CLI="$<TARGET_FILE:rinskit_cli>")
target_link_libraries(rinskit_test_support INTERFACE rinskit_test_paths)
target_compile_options(rinskit_test_support INTERFACE -include ${CMAKE_CURRENT_SOURCE_DIR}/support/paths.hpp)

foreach(module support math earth rotation imu nav filter calib analysis synthesis noise traj aid io pipeline study apps)
  rinskit_add_test_module(${module})
endforeach()
foreach(module synthesis noise pipeline study apps)
  if(TARGET rinskit_${module}_tests)
    target_link_libraries(rinskit_${module}_tests PRIVATE rinskit_pipeline)
  endif()
endforeach()
# The CLI tests run the built binary (the pipeline's in-service calibration test makes its
# records with it too).
foreach(module apps pipeline)
  if(TARGET rinskit_${module}_tests)
    add_dependencies(rinskit_${module}_tests rinskit_cli)
  endif()
endforeach()

# The Python tests (pytest, Debian's /usr/bin/python3) against the module in the build tree.
if(RINSKIT_BUILD_PYTHON)
  set(RINSKIT_PYTEST_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RINSKIT_CLI=$<TARGET_FILE:rinskit_cli>;RINSKIT_SOURCE_DIR=${PROJECT_SOURCE_DIR};RINSKIT_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts")
  foreach(group "binding:test_binding.py test_examples.py test_records.py test_aiding.py" "interrupt:test_interrupt.py"
                "study:test_plots.py test_report.py test_dask.py")
    string(REPLACE ":" ";" parts "${group}")
    list(GET parts 0 name)
    list(GET parts 1 files)
    separate_arguments(files)
    list(TRANSFORM files PREPEND ${PROJECT_SOURCE_DIR}/python/tests/)
    add_test(NAME python.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${files})
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${RINSKIT_PYTEST_ENV}" LABELS python TIMEOUT 900)
  endforeach()
  # Ctrl-C's latency is wall time: alone on the machine, not beside the paper study's workers
  # (beside them on 2 cores it measured 1.0-1.7 s where alone it is well under 1 s).
  set_tests_properties(python.interrupt PROPERTIES RUN_SERIAL TRUE)
endif()

# The longest tests start first. On a fresh clone ctest has no timings of an earlier run to order
# by, so it ran them in declaration order and the longest (the paper study, 20+ min under the
# sanitizers) started last, alone on the machine (docs/robustness.md, "CI time"). COST orders
# them; the discovered tests exist only once their own include files have run, so the costs are
# set in an include file appended after them (a name not present, in a build without that
# module, is ignored by ctest).
set(RINSKIT_LONG_TESTS
    "PaperCli.QuickRunWritesEverySection 1000"
    "CalibrationFilter.ModelPropagationPredictsEachInjectedErrorOverAnHour 95"
    "Results.TheCalibrationSectionsCarryTheirTables 90"
    "AidedNavigator.DampingDecaysTheSchulerOscillationAtTheDesignedRate 65"
    "Calibration.AllOptionsRecoverNonlinearityLeverArmsAndTimeOffset 65"
    "SeaRecalibration.TracksAStepAndNavigatesWithinItsSigma 64"
    "CalibrateCli.InServiceOnAVoyageWithGnssRecoversTable7 63"
    "Results.Table4And3MatchThePaperAndTheSummaryHasEveryScheme 55"
    "RunCli.ModulationBeatsStrapdownAndFan48BeatsYuan16 54"
    "StudyCli.KilledAndResumedGivesTheSameResults 53"
    "Calibration.ErrorsAreConsistentWithTheirSigmaOverSeeds 51"
    "MonteCarlo.SameResultOnAnyNumberOfThreadsAndSensibleStatistics 44")
set(costs "")
foreach(entry IN LISTS RINSKIT_LONG_TESTS)
  separate_arguments(entry)
  list(GET entry 0 name)
  list(GET entry 1 cost)
  string(APPEND costs "set_tests_properties([=[${name}]=] PROPERTIES COST ${cost})\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/rinskit_test_costs.cmake "${costs}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/rinskit_test_costs.cmake)
if(RINSKIT_BUILD_PYTHON)
  set_tests_properties(python.study PROPERTIES COST 50)
endif()
