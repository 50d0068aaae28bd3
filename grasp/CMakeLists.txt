# Bullet: Debian ships single- and double-precision builds. We deliberately link the
# double-precision (-float64) libraries, so btScalar == double == Eigen's scalar, and define
# BT_USE_DOUBLE_PRECISION to match (DESIGN.md trap). The top-level find_package(Bullet) found the
# single-precision config, so the -float64 libraries are looked up here by name. Any other module
# linking Bullet into the same program must pick the same variant.
set(S2G_BULLET_F64_LIBS)
foreach(lib BulletDynamics BulletCollision LinearMath)
  find_library(S2G_${lib}_F64 NAMES ${lib}-float64 REQUIRED)
  list(APPEND S2G_BULLET_F64_LIBS ${S2G_${lib}_F64})
endforeach()
find_path(S2G_BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)

s2g_module(grasp
  SOURCES
    src/collision_scene.cc
    src/grasp_bench.cc
    src/hand.cc
    src/gripper.cc
    src/mass_properties.cc
    src/planner.cc
    src/qhull_util.cc
    src/quality.cc
    src/robust.cc
    src/trial.cc
  PUBLIC_DEPS s2g::core Eigen3::Eigen
  PRIVATE_DEPS fcl TBB::tbb yaml-cpp ${S2G_BULLET_F64_LIBS} ${QHULL_R_LIB})
target_include_directories(s2g_grasp SYSTEM PRIVATE ${S2G_BULLET_INCLUDE_DIR})
target_compile_definitions(s2g_grasp PRIVATE BT_USE_DOUBLE_PRECISION
  S2G_GRIPPER_LIBRARY="${CMAKE_CURRENT_SOURCE_DIR}/grippers")
