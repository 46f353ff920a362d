# The house rules the build checks (docs/architecture.md, "Rules the build checks"):
#   warnings   every target the tree compiles goes through skinning_warnings()
#              (cmake/SkinningPlugin.cmake); configuring fails naming a target that does not
#   abi        ctest abi.plugin_api: the headers a plugin's entry point reaches may change
#              only together with SKINNING_PLUGIN_API_VERSION (tools/abi_fingerprint.py)
#   format     ctest style.clang_format, with -DSKINNING_CHECK_FORMAT=ON: every tracked
#              .cpp/.h is formatted as .clang-format says (tools/check_format.sh)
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

# The code base is formatted (tools/format.sh); the check keeps it so.
option(SKINNING_CHECK_FORMAT "Register the ctest style.clang_format (every tracked .cpp/.h as clang-format formats it)" ON)

if(SKINNING_BUILD_TESTS)
  find_program(SKINNING_PYTHON3 python3)
  if(SKINNING_PYTHON3)
    # The ABI headers changed only together with SKINNING_PLUGIN_API_VERSION; record a
    # new version's fingerprint with: python3 tools/abi_fingerprint.py --update
    add_test(NAME abi.plugin_api
             COMMAND ${SKINNING_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/abi_fingerprint.py --root ${PROJECT_SOURCE_DIR})
    # The fingerprint itself: blind to comments and formatting, not to a changed token.
    add_test(NAME abi.fingerprint_self_test
             COMMAND ${SKINNING_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/abi_fingerprint.py --root ${PROJECT_SOURCE_DIR}
                     --self-test)
  else()
    message(WARNING "python3 not found: the abi.plugin_api test is not registered")
  endif()

  if(SKINNING_CHECK_FORMAT)
    find_program(SKINNING_CLANG_FORMAT NAMES clang-format clang-format-14)
    if(NOT SKINNING_CLANG_FORMAT)
      message(SEND_ERROR "SKINNING_CHECK_FORMAT is ON but clang-format was not found (apt-get install clang-format)")
    endif()
    add_test(NAME style.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_format.sh ${PROJECT_SOURCE_DIR})
    set_tests_properties(style.clang_format PROPERTIES ENVIRONMENT "CLANG_FORMAT=${SKINNING_CLANG_FORMAT}" TIMEOUT 300)
  endif()
endif()
