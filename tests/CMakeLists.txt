find_package(GTest REQUIRED)
include(GoogleTest)

set(SS_TEST_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/output)
file(MAKE_DIRECTORY ${SS_TEST_OUTPUT_DIR})

set(SS_TEST_ENVIRONMENT "")
if(SS_SANITIZE)
  set(SS_TEST_ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()

# One executable per test file: tests/<layer>/test_<unit>.cpp -> test_<unit>.
function(ss_add_tests layer library)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/test_*.cpp)
  foreach(source ${sources})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_paths.cpp
                           ${CMAKE_CURRENT_SOURCE_DIR}/support/deflate.cpp)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${library} GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      SS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      SS_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
      SS_TEST_OUTPUT_DIR="${SS_TEST_OUTPUT_DIR}"
      SS_STUDIO_BINARY="$<TARGET_FILE:strand-studio>"
      SS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
    add_dependencies(${name} ss_resources)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 900 LABELS ${layer} ENVIRONMENT "${SS_TEST_ENVIRONMENT}")
  endforeach()
endfunction()

ss_add_tests(core ss_core)
ss_add_tests(render ss_render)
ss_add_tests(app ss_app)

# The Poisson client and scan tests run the helper executable they are built next to.
foreach(name test_poisson_client test_scan_pipeline)
  if(TARGET ${name})
    add_dependencies(${name} strand-studio-poisson)
    target_compile_definitions(${name} PRIVATE
      SS_POISSON_HELPER="$<TARGET_FILE:strand-studio-poisson>")
  endif()
endforeach()

include(${CMAKE_CURRENT_SOURCE_DIR}/readers/usd_readers.cmake)
