# Every sub-folder with a CMakeLists.txt is a plugin; disable one with
# -DSKINNING_PLUGIN_<FOLDER>=OFF (e.g. -DSKINNING_PLUGIN_DQS=OFF).
file(GLOB plugin_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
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
