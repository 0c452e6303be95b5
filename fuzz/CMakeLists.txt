# Fuzz targets of every reader and parser (docs/robustness.md).
#  - replay_<target>: the target linked with replay_main.cpp, in every build with tests: runs the
#    seed corpus (corpus/<target>/) and every input that once made a finding
#    (regressions/<target>/) as the ctest test fuzz_replay_<target>.
#  - fuzz_<target>: the target linked with libFuzzer (clang, -DRINSKIT_BUILD_FUZZ=ON;
#    scripts/fuzz.sh builds and runs them).
# A new reader gets its target here: fuzz_NAME.cpp, NAME in the list below, seeds in corpus/NAME/.
# (One line: scripts/fuzz.sh reads it.)
set(RINSKIT_FUZZ_TARGETS scheme error_model calibration run_config study quantity psins_imu imu_csv imu_bin truth_csv psins_clbt search gnss_file velocity_log)

foreach(t ${RINSKIT_FUZZ_TARGETS})
  if(RINSKIT_BUILD_TESTS)
    add_executable(replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_link_libraries(replay_${t} PRIVATE rinskit_pipeline)
    rinskit_warnings(replay_${t})
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    endif()
    add_test(NAME fuzz_replay_${t} COMMAND replay_${t} ${inputs})
    set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS fuzz)
  endif()
  if(RINSKIT_BUILD_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    rinskit_fuzz_coverage(fuzz_${t})
    target_link_libraries(fuzz_${t} PRIVATE rinskit_pipeline)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    rinskit_warnings(fuzz_${t})
  endif()
endforeach()
if(RINSKIT_BUILD_FUZZ)
  list(TRANSFORM RINSKIT_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE fuzz_executables)
  add_custom_target(rinskit_fuzz DEPENDS ${fuzz_executables})
endif()
