# Every sub-folder with a CMakeLists.txt is a plugin; disable one with
# -DSKINNING_PLUGIN_<FOLDER>=OFF (e.g. -DSKINNING_PLUGIN_DQS=OFF).
file(GLOB plugin_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT plugin_dirs)
foreach(dir ${plugin_dirs})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    string(TOUPPER ${dir} upper)
    option(SKINNING_PLUGIN_${upper} "Build the ${dir} plugin" ON)
    if(SKINNING_PLUGIN_${upper})
      add_subdirectory(${dir})
    endif()
  endif()
endforeach()

# One target that builds every plugin module (the executables depend on it, so
# `ninja skinning` also builds what it will load at run time).
get_property(all_plugins GLOBAL PROPERTY SKINNING_PLUGIN_TARGETS)
add_custom_target(skinning_all_plugins DEPENDS ${all_plugins})

# Modules of plugins that no longer exist or are disabled would otherwise stay
# in bin/plugins and keep being loaded: remove every skinning_plugin_*.so there
# that this configuration does not build (at configure time, which a removed or
# disabled folder triggers through the glob above and the option).
file(GLOB existing_modules ${SKINNING_PLUGIN_OUTPUT_DIR}/skinning_plugin_*.so)
foreach(module ${existing_modules})
  get_filename_component(module_name ${module} NAME_WE)
  if(NOT module_name IN_LIST all_plugins)
    message(STATUS "removing the stale plugin module ${module} (its plugin is gone or disabled)")
    file(REMOVE ${module})
  endif()
endforeach()
