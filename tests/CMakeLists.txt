# Tests mirror the source paths: tests/engine/mesh_io_test.cpp tests engine/src/mesh_io.cpp.
# GoogleTest registration and CTest discovery only: no hand-kept lists. Asserts stay on (no NDEBUG).
set(SKULLCUT_TEST_DEFINITIONS
  SKULLCUT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SKULLCUT_CGAL_DATA_DIR="${SKULLCUT_CGAL_DATA_DIR}/data"
  SKULLCUT_ASSETS_DIR="${SKULLCUT_ASSETS_DIR}"
  SKULLCUT_BINARY_DIR="${CMAKE_BINARY_DIR}"
  SKULLCUT_CGAL_DATA_TARBALL_FOR_TESTS="${SKULLCUT_CGAL_DATA_TARBALL}")

set(SKULLCUT_TEST_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/support/test_shapes.cpp)

if(SKULLCUT_BUILD_TESTS)
  include(GoogleTest)
  # One executable per module; tests that need CGAL (as an independent referee) live in *_cgal_test.cpp
  # and get their own executable so the heavy headers compile in few translation units.
  foreach(module engine cut haptic app)
    file(GLOB all_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
    set(plain_tests)
    set(cgal_tests)
    foreach(t ${all_tests})
      if(t MATCHES "_cgal_test\\.cpp$")
        list(APPEND cgal_tests ${t})
      else()
        list(APPEND plain_tests ${t})
      endif()
    endforeach()
    foreach(kind plain cgal)
      if(NOT ${kind}_tests)
        continue()
      endif()
      set(target ${module}_tests)
      if(kind STREQUAL "cgal")
        set(target ${module}_cgal_tests)
      endif()
      add_executable(${target} ${${kind}_tests} ${SKULLCUT_TEST_SUPPORT})
      target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
      target_link_libraries(${target} PRIVATE skullcut::engine skullcut::json GTest::gtest_main skullcut_warnings)
      if(TARGET skullcut::${module})
        target_link_libraries(${target} PRIVATE skullcut::${module})
      endif()
      if(kind STREQUAL "cgal")
        target_link_libraries(${target} PRIVATE skullcut::cgal)
      endif()
      if(module STREQUAL "app")
        target_compile_definitions(${target} PRIVATE SKULLCUT_EXE="$<TARGET_FILE:skullcut>")
        add_dependencies(${target} skullcut)
      endif()
      target_compile_definitions(${target} PRIVATE ${SKULLCUT_TEST_DEFINITIONS})
      target_compile_options(${target} PRIVATE -UNDEBUG)
      gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
    endforeach()
  endforeach()
  # The device plugins the haptic tests load with dlopen (tests/haptic/plugins).
  add_subdirectory(haptic/plugins)
  add_dependencies(haptic_tests skullcut_sim_arm_plugin skullcut_wrong_version_plugin)
  target_compile_definitions(haptic_tests PRIVATE
    SKULLCUT_SIM_ARM_PLUGIN="$<TARGET_FILE:skullcut_sim_arm_plugin>"
    SKULLCUT_WRONG_VERSION_PLUGIN="$<TARGET_FILE:skullcut_wrong_version_plugin>")
  target_include_directories(haptic_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/haptic/plugins)
  target_link_libraries(haptic_tests PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(app_tests skullcut_sim_arm_plugin)
  target_compile_definitions(app_tests PRIVATE SKULLCUT_SIM_ARM_PLUGIN="$<TARGET_FILE:skullcut_sim_arm_plugin>")
endif()

if(SKULLCUT_BUILD_BENCHMARKS)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(b ${bench_sources})
    get_filename_component(name ${b} NAME_WE)
    add_executable(${name} ${b} ${SKULLCUT_TEST_SUPPORT})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
    target_link_libraries(${name} PRIVATE skullcut::engine skullcut::cut skullcut::haptic skullcut::json benchmark::benchmark
                          skullcut_warnings)
    if(name MATCHES "_cgal_bench$")
      target_link_libraries(${name} PRIVATE skullcut::cgal)
    endif()
    target_compile_definitions(${name} PRIVATE ${SKULLCUT_TEST_DEFINITIONS})
  endforeach()
endif()

if(TARGET plugin_device_bench AND TARGET skullcut_sim_arm_plugin)
  add_dependencies(plugin_device_bench skullcut_sim_arm_plugin)
  target_compile_definitions(plugin_device_bench PRIVATE SKULLCUT_SIM_ARM_PLUGIN="$<TARGET_FILE:skullcut_sim_arm_plugin>")
endif()

if(SKULLCUT_FUZZ)
  add_subdirectory(fuzz)
endif()
