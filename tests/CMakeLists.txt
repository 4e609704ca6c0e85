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

# ---- Reader checks (tests/readers, docs/readers.md): exported files opened by the Khronos glTF
# validator and by Blender. They skip (exit 77) when the tool is missing; `run.sh test` installs
# both (packaging/test-packages.txt, npm into ${CMAKE_BINARY_DIR}/tools). ----
add_executable(readers_gltf_writer readers/gltf_writer.cpp)
target_include_directories(readers_gltf_writer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(readers_gltf_writer PRIVATE ss_core)

set(SS_READERS_ENVIRONMENT
    "SS_STUDIO=$<TARGET_FILE:strand-studio>"
    "SS_GLTF_WRITER=$<TARGET_FILE:readers_gltf_writer>"
    "SS_TEST_OUTPUT_DIR=${SS_TEST_OUTPUT_DIR}"
    "SS_TOOLS_DIR=${CMAKE_BINARY_DIR}/tools")
# glTF files the C++ suite writes through write_gltf and leaves in SS_TEST_OUTPUT_DIR: the
# validator also reads these, after the tests that write them when both run.
file(STRINGS readers/suite_gltf_files.txt SS_SUITE_GLTF_LINES REGEX "^[^#]")
set(SS_SUITE_GLTF_WRITERS "")
foreach(line ${SS_SUITE_GLTF_LINES})
  string(REGEX REPLACE "^[^ ]+ +" "" writer "${line}")
  list(APPEND SS_SUITE_GLTF_WRITERS "${writer}")
endforeach()
list(REMOVE_DUPLICATES SS_SUITE_GLTF_WRITERS)

add_test(NAME gltf_validator
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readers/gltf_validator.sh)
add_test(NAME blender_import
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readers/blender_import.sh)
set_tests_properties(gltf_validator blender_import PROPERTIES
                     SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS readers
                     ENVIRONMENT "${SS_READERS_ENVIRONMENT}")
set_tests_properties(gltf_validator PROPERTIES DEPENDS "${SS_SUITE_GLTF_WRITERS}")

include(${CMAKE_CURRENT_SOURCE_DIR}/readers/usd_readers.cmake)

# ---- The short fuzz run (tests/fuzz, docs/reliability.md): each target of tests/fuzz/targets.txt
# for a fixed number of executions from its seeds. The targets are a separate clang build
# (`bash tests/fuzz/run.sh --build`, done by `bash packaging/run.sh test`) in build/fuzz; without
# it these tests are skipped and say so.
set(SS_FUZZ_BUILD_DIR ${CMAKE_BINARY_DIR}/fuzz CACHE PATH "Build tree of the fuzz targets")
file(STRINGS ${CMAKE_SOURCE_DIR}/tests/fuzz/targets.txt SS_FUZZ_ROWS REGEX "^[a-z]")
foreach(row ${SS_FUZZ_ROWS})
  string(REGEX REPLACE "[ \t]+" ";" row "${row}")
  list(GET row 0 name)
  list(GET row 3 runs)
  add_test(NAME fuzz_short.${name}
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run.sh --short ${name} ${runs})
  set_tests_properties(fuzz_short.${name} PROPERTIES
                       ENVIRONMENT "SS_FUZZ_BUILD=${SS_FUZZ_BUILD_DIR}"
                       SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS fuzz)
endforeach()
