# libFuzzer targets (SS_FUZZ=ON, clang): one per reader, listed in targets.txt. They link only
# the readers' part of core, compiled here with the same instrumentation (coverage, ASan,
# UBSan). tests/fuzz/run.sh runs them; docs/reliability.md says how and what was found.
set(SS_FUZZ_CORE_DIRS io scene anim jobs memory)
set(SS_FUZZ_CORE_SOURCES
    ${PROJECT_SOURCE_DIR}/core/geom/closest_point.cpp
    ${PROJECT_SOURCE_DIR}/core/geom/surface_query.cpp
    ${PROJECT_SOURCE_DIR}/core/groom/guide_binding.cpp
    ${PROJECT_SOURCE_DIR}/core/scan/tof_capture_io.cpp)
foreach(dir ${SS_FUZZ_CORE_DIRS})
  file(GLOB dir_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/${dir}/*.cpp)
  list(APPEND SS_FUZZ_CORE_SOURCES ${dir_sources})
endforeach()
# Not a reader, and clang 14 rejects its optional of a nested struct with default member
# initialisers (a known clang defect); the readers never reach it.
list(FILTER SS_FUZZ_CORE_SOURCES EXCLUDE REGEX "/core/scene/undo_stack\\.cpp$")
add_library(ss_fuzz_core STATIC ${SS_FUZZ_CORE_SOURCES})
target_include_directories(ss_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(ss_fuzz_core SYSTEM PUBLIC ${SS_OPENCV_INCLUDE_DIR})
target_compile_definitions(ss_fuzz_core PUBLIC _USE_MATH_DEFINES)
target_link_libraries(ss_fuzz_core PUBLIC Eigen3::Eigen OpenMeshCore nlohmann_json::nlohmann_json
                                           PNG::PNG JPEG::JPEG TIFF::TIFF ZLIB::ZLIB TBB::tbb Threads::Threads
                                           ${SS_OPENCV_LIBRARIES} embree TinyGLTF::TinyGLTF)

add_library(ss_fuzz_input STATIC fuzz_input.cpp)
target_link_libraries(ss_fuzz_input PUBLIC ss_fuzz_core)

# Writes the seed corpora from the project's own writers: fuzz_seeds OUTDIR.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE ss_fuzz_input)

add_custom_target(ss_fuzz)
add_dependencies(ss_fuzz fuzz_seeds)
file(STRINGS targets.txt target_rows REGEX "^[a-z]")
foreach(row ${target_rows})
  string(REGEX REPLACE "[ \t]+" ";" row "${row}")
  list(GET row 0 name)
  list(GET row 1 source)
  list(GET row 2 definition)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ss_fuzz_input)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  if(NOT definition STREQUAL "-")
    target_compile_definitions(fuzz_${name} PRIVATE ${definition})
  endif()
  add_dependencies(ss_fuzz fuzz_${name})
endforeach()
