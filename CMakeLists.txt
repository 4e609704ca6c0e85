cmake_minimum_required(VERSION 3.25)
project(StrandStudio VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SS_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan)" OFF)

add_compile_options(-Wall -Wextra)
if(SS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SS_FUZZ)
  # Everything is instrumented for coverage and checked by ASan and UBSan; only the fuzz targets
  # link libFuzzer's driver (tests/fuzz/CMakeLists.txt).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SS_FUZZ needs clang (CC=clang CXX=clang++): libFuzzer is part of it")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian 12 package, listed in packaging/debian-packages.txt.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(TIFF 4.5 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(embree 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
# Debian splits OpenCV per module and ships its CMake package only with the full libopencv-dev,
# which drags in VTK and more; the four modules used here are found one by one.
find_path(SS_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs calib3d)
  find_library(SS_OPENCV_${module} opencv_${module} REQUIRED)
  list(APPEND SS_OPENCV_LIBRARIES ${SS_OPENCV_${module}})
endforeach()

set(SS_IMGUI_BACKENDS_DIR /usr/share/doc/libimgui-dev/examples/backends
    CACHE PATH "Dear ImGui backend sources shipped by libimgui-dev")
find_path(SS_IMGUI_BACKEND_HEADERS imgui_impl_opengl3.h PATHS /usr/include/imgui/backends REQUIRED)

# ---- core: scene graph, formats, solvers. No GL, no ImGui. ----
file(GLOB_RECURSE SS_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(ss_core STATIC ${SS_CORE_SOURCES})
# Lets the Adam loop's square roots vectorise (sqrt of a negative never happens there); no
# contraction into FMAs, so that every instruction set rounds as the scalar code does.
set_source_files_properties(core/fit/adam.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-ffp-contract=off")
target_include_directories(ss_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ss_core PUBLIC _USE_MATH_DEFINES)
target_include_directories(ss_core SYSTEM PUBLIC ${SS_OPENCV_INCLUDE_DIR})
target_link_libraries(ss_core PUBLIC Eigen3::Eigen OpenMeshCore nlohmann_json::nlohmann_json
                                      PNG::PNG JPEG::JPEG TIFF::TIFF ZLIB::ZLIB TBB::tbb Threads::Threads
                                      ${SS_OPENCV_LIBRARIES} embree TinyGLTF::TinyGLTF)

# ---- render: engine interface, GL 3.3 core backend, offscreen contexts. ----
# The ImGui OpenGL3 backend is compiled here with our loader, so every GL call in the program
# goes through render/gl/gl_loader.
file(GLOB_RECURSE SS_RENDER_SOURCES CONFIGURE_DEPENDS render/*.cpp)
add_library(ss_render STATIC ${SS_RENDER_SOURCES} ${SS_IMGUI_BACKENDS_DIR}/imgui_impl_opengl3.cpp)
target_include_directories(ss_render PUBLIC ${SS_IMGUI_BACKEND_HEADERS})
target_link_libraries(ss_render PUBLIC ss_core PkgConfig::IMGUI PRIVATE PkgConfig::OSMESA ${CMAKE_DL_LIBS})
set_source_files_properties(${SS_IMGUI_BACKENDS_DIR}/imgui_impl_opengl3.cpp PROPERTIES
  COMPILE_DEFINITIONS IMGUI_IMPL_OPENGL_LOADER_CUSTOM
  COMPILE_OPTIONS "-include;${CMAKE_CURRENT_SOURCE_DIR}/render/gl/gl_loader.hpp;-w")

# ---- panels: one ImGui view per file. ----
file(GLOB_RECURSE SS_PANELS_SOURCES CONFIGURE_DEPENDS panels/*.cpp)
add_library(ss_panels STATIC ${SS_PANELS_SOURCES})
target_link_libraries(ss_panels PUBLIC ss_render PkgConfig::IMGUI)

# ---- app: window, CLI, jobs, autosave, settings. ----
file(GLOB_RECURSE SS_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
list(FILTER SS_APP_SOURCES EXCLUDE REGEX ".*/app/main\\.cpp$")
list(FILTER SS_APP_SOURCES EXCLUDE REGEX ".*/app/poisson/.*")
add_library(ss_app STATIC ${SS_APP_SOURCES} ${SS_IMGUI_BACKENDS_DIR}/imgui_impl_glfw.cpp)
target_link_libraries(ss_app PUBLIC ss_panels glfw)
target_compile_definitions(ss_app PUBLIC GLFW_INCLUDE_NONE
                                          SS_VERSION="${PROJECT_VERSION}")
set_source_files_properties(${SS_IMGUI_BACKENDS_DIR}/imgui_impl_glfw.cpp PROPERTIES COMPILE_OPTIONS "-w")

add_executable(strand-studio app/main.cpp)
target_link_libraries(strand-studio PRIVATE ss_app)
set_target_properties(strand-studio PROPERTIES BUILD_RPATH_USE_ORIGIN ON)

# Poisson reconstruction runs in its own process: Open3D's shared library exports its own Dear
# ImGui and links GL, neither of which may meet the studio's (docs/poisson.md).
find_package(Open3D REQUIRED)
add_executable(strand-studio-poisson app/poisson/poisson_main.cpp)
target_link_libraries(strand-studio-poisson PRIVATE Open3D::Open3D)
add_dependencies(strand-studio strand-studio-poisson)
include(GNUInstallDirs)
install(TARGETS strand-studio-poisson RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Resources sit next to the binary in the build tree, and in share/ when installed; the binary
# looks for them relative to its own path.
add_custom_target(ss_resources ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/resources
          ${CMAKE_CURRENT_BINARY_DIR}/resources
  COMMENT "Copying resources")
add_dependencies(strand-studio ss_resources)

if(SS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(packaging/CPackConfig.cmake)
