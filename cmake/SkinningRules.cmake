# The house rules the build checks (docs/architecture.md, "Rules the build checks"):
#   warnings   every target the tree compiles goes through skinning_warnings()
#              (cmake/SkinningPlugin.cmake); configuring fails naming a target that does not
# Included once at the end of the top-level CMakeLists.txt, after every target exists.

# Every compiled target of the tree, collected from the directories under `dir`.
function(_skinning_compiled_targets dir out)
  set(result)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$")
      list(APPEND result ${target})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(subdir IN LISTS subdirs)
    _skinning_compiled_targets(${subdir} sub)
    list(APPEND result ${sub})
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

_skinning_compiled_targets(${PROJECT_SOURCE_DIR} _skinning_targets)
set(_skinning_without_warnings)
foreach(target IN LISTS _skinning_targets)
  get_target_property(with_warnings ${target} SKINNING_WARNINGS)
  if(NOT with_warnings)
    list(APPEND _skinning_without_warnings ${target})
  endif()
endforeach()
if(_skinning_without_warnings)
  list(JOIN _skinning_without_warnings ", " _skinning_list)
  message(SEND_ERROR "targets built without the project's warnings: ${_skinning_list}. "
                     "Call skinning_warnings(<target>) after creating each (cmake/SkinningPlugin.cmake).")
endif()
