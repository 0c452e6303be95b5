add_library(rinskit_test_support INTERFACE)
target_include_directories(rinskit_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rinskit_test_support INTERFACE GTest::gtest Eigen3::Eigen)

foreach(module math earth rotation imu nav filter calib analysis synthesis io apps)
  rinskit_add_test_module(${module})
endforeach()
# The CLI tests run the built binary.
if(TARGET rinskit_apps_tests)
  add_dependencies(rinskit_apps_tests rinskit_cli)
endif()
