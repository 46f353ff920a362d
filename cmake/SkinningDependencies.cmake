# Finds every third-party dependency once; all come from Debian 12 packages
# (scripts/setup.sh installs them).

find_package(Eigen3 3.3 REQUIRED NO_MODULE)        # Eigen3::Eigen
find_package(OpenMesh REQUIRED)                     # OpenMeshCore, OpenMeshTools
find_package(Threads REQUIRED)

# SuiteSparse 5.12 (Debian 12) ships no CMake config: import CHOLMOD by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
  set(SKINNING_HAVE_CHOLMOD ON)
else()
  message(WARNING "CHOLMOD not found: sparse factorizations fall back to Eigen's SimplicialLDLT")
  set(SKINNING_HAVE_CHOLMOD OFF)
endif()

find_package(CGAL REQUIRED)                         # CGAL::CGAL (keep it in few files)
if(SKINNING_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(SKINNING_BUILD_BENCHMARKS AND NOT SKINNING_CORE_ONLY)
  find_package(benchmark REQUIRED)
endif()
