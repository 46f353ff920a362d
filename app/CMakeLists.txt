add_subdirectory(cli)
if(SKINNING_BUILD_GUI)
  add_subdirectory(gui)
endif()
