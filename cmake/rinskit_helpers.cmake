# Warnings only on our own targets, never on consumers.
function(rinskit_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-deprecated-declarations)
endfunction()

# One test executable per module folder: tests/<module>/*_test.cpp -> rinskit_<module>_tests.
function(rinskit_add_test_module module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  set(target rinskit_${module}_tests)
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE rinskit rinskit_io rinskit_test_support GTest::gtest GTest::gtest_main GTest::gmock)
  rinskit_warnings(${target})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()
