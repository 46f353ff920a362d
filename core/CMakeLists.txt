# skinning_core: Qt-free library with I/O, skeleton, animation, rotations and the
# plugin interfaces and loader. Shared, so run-time plugins link against it.
add_library(skinning_core SHARED
  src/error.cpp
  src/mesh.cpp
  src/skeleton.cpp
  src/rotation.cpp
  src/animation.cpp
  src/node_animation.cpp
  src/skin_import.cpp
  src/character.cpp
  src/synthetic.cpp
  src/reference_frames.cpp
  src/session.cpp
  src/workbench.cpp
  src/frame_export.cpp
  src/course_layout.cpp
  src/method_text.cpp
  src/metrics.cpp
  src/pose_metrics.cpp
  src/parallel.cpp
  src/huge_pages.cpp
  src/io/text_reader.cpp
  src/io/output_file.cpp
  src/io/number_parsing.cpp
  src/io/dmat.cpp
  src/io/obj.cpp
  src/io/ply.cpp
  src/io/npy.cpp
  src/io/mapped_file.cpp
  src/io/skeleton_io.cpp
  src/io/experiment_file.cpp
  src/plugin/deformer.cpp
  src/plugin/parameters.cpp
  src/plugin/plugin_manager.cpp
  src/geometry/sparse_cholesky.cpp
  src/geometry/sparse_weights.cpp
  src/geometry/face_rotations.cpp
  src/geometry/poisson_stitching.cpp
  src/geometry/laplacian.cpp
  src/geometry/polyharmonic.cpp
  src/geometry/tet_laplacian.cpp
  src/geometry/tetrahedralize.cpp
  src/geometry/weight_domain.cpp
  src/geometry/weight_problem.cpp
  src/geometry/smoothing.cpp
  src/geometry/crease.cpp
  src/geometry/cross_section.cpp
  src/geometry/quaternion_blend.cpp
  src/geometry/subdivision.cpp
  src/handle_claims.cpp
  src/bone_posing.cpp
  src/keyed_clip.cpp
  src/handle_comparison.cpp)
target_include_directories(skinning_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(skinning_core PROPERTIES EXPORT_NAME core VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
add_library(skinning::core ALIAS skinning_core)
# CGAL (header-only) is compiled in src/geometry/bone_proximity.cpp and
# src/geometry/self_intersections.cpp only, as an object library of its own: CGAL's compile flags (-frounding-math, which keeps
# square roots from vectorizing) stay in that file and off the kernels.
add_library(skinning_core_cgal OBJECT src/geometry/bone_proximity.cpp src/geometry/self_intersections.cpp)
target_include_directories(skinning_core_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinning_core_cgal PRIVATE Eigen3::Eigen CGAL::CGAL)
set_target_properties(skinning_core_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)
skinning_warnings(skinning_core_cgal)
# Experiment files are JSON, read with nlohmann/json (header-only, in src/io/experiment_file.cpp only).
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(skinning_core PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json OpenMeshCore skinning_core_cgal ${CMAKE_DL_LIBS})
target_compile_definitions(skinning_core PRIVATE
  SKINNING_BUILD_PLUGIN_DIR="${SKINNING_PLUGIN_OUTPUT_DIR}" SKINNING_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  _USE_MATH_DEFINES)
# -fno-math-errno: sqrt need not set errno (nothing here reads it), so loops
# with a square root vectorize; results are unchanged.
target_compile_options(skinning_core PRIVATE -fno-math-errno)
skinning_warnings(skinning_core)
# oneTBB runs the parallel loops (parallel.cpp only; plugins see parallel.h).
find_package(TBB REQUIRED)
target_link_libraries(skinning_core PRIVATE TBB::tbb)
if(SKINNING_HAVE_CHOLMOD)
  target_link_libraries(skinning_core PRIVATE SuiteSparse::CHOLMOD)
  target_compile_definitions(skinning_core PRIVATE SKINNING_HAVE_CHOLMOD)
endif()
