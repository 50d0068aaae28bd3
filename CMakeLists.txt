cmake_minimum_required(VERSION 3.22)
# C is declared because Debian's PCL config pulls in VTK, whose targets need MPI C (DESIGN.md traps).
project(scan2grasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(S2G_BUILD_TESTS "Build the GoogleTest suite" ON)
option(S2G_BUILD_BENCH "Build the Google Benchmark suite" ON)
# Sanitizer build (`make test SANITIZE=address,undefined`, README): every target of ours built with
# these sanitizers, any finding fatal (-fno-sanitize-recover), so it fails its test.
set(S2G_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for our code, e.g. address,undefined")
# libFuzzer targets under tests/fuzz (clang only): our libraries carry libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link), the targets link libFuzzer's main.
option(S2G_FUZZ "Build the libFuzzer targets (tests/fuzz; clang only)" OFF)
if(S2G_SANITIZE)
  # Line tables are all a sanitizer report needs (file:line per frame); full -g makes the build slower.
  add_compile_options(-fsanitize=${S2G_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer
                      -gline-tables-only)
  add_link_options(-fsanitize=${S2G_SANITIZE})
endif()
if(S2G_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "S2G_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(MPI COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features sample_consensus segmentation filters surface)
find_package(embree 3 REQUIRED)
find_package(fcl REQUIRED)
find_package(Bullet REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_library(QHULL_R_LIB qhull_r REQUIRED)
# Bullet: Debian ships single- and double-precision builds. We deliberately link the
# double-precision (-float64) libraries, so btScalar == double == Eigen's scalar, and define
# BT_USE_DOUBLE_PRECISION to match (DESIGN.md trap). find_package(Bullet) above found the
# single-precision config, so the -float64 libraries are looked up here by name, once, for every
# module that links Bullet (scenes' settling, grasp's trials): one program, one variant.
set(S2G_BULLET_F64_LIBS)
foreach(lib BulletDynamics BulletCollision LinearMath)
  find_library(S2G_${lib}_F64 NAMES ${lib}-float64 REQUIRED)
  list(APPEND S2G_BULLET_F64_LIBS ${S2G_${lib}_F64})
endforeach()
find_path(S2G_BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
# s2g_link_bullet(TARGET): Bullet as a PRIVATE backend of TARGET, in double precision.
function(s2g_link_bullet target)
  target_link_libraries(${target} PRIVATE ${S2G_BULLET_F64_LIBS})
  target_include_directories(${target} SYSTEM PRIVATE ${S2G_BULLET_INCLUDE_DIR})
  target_compile_definitions(${target} PRIVATE BT_USE_DOUBLE_PRECISION)
endfunction()

# Warnings apply to our own code only.
function(s2g_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()

# s2g_module(NAME SOURCES... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
function(s2g_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(s2g_${name} STATIC ${M_SOURCES})
  add_library(s2g::${name} ALIAS s2g_${name})
  target_include_directories(s2g_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(s2g_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  s2g_warnings(s2g_${name})
endfunction()

set(S2G_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(S2G_SHARED_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared)

foreach(module core scenes sim modeling grasp eval reports bench/lib cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
if(S2G_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  enable_testing()
  add_subdirectory(tests)
endif()
if(S2G_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
