# skinning-viewer: the Qt 6 host (the only part of the project that uses Qt).
find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGLWidgets OpenGL Concurrent)
find_package(GIF REQUIRED)
set(CMAKE_AUTOMOC ON)
# Everything but main() is a library, so the GUI test drives the same window.
add_library(skinning_viewer_lib STATIC main_window.cpp main_window_controls.cpp main_window_pipeline.cpp
  main_window_export.cpp frame_composer.cpp mesh_view.cpp parameter_form.cpp colors.cpp gif_writer.cpp
  color_modes.cpp references.cpp value_export.cpp experiment.cpp image_output.cpp vertex_buffer.cpp
  frame_composer_slice.cpp slice_plane.cpp section_inset.cpp metrics_timeline.cpp metrics_panel.cpp
  main_window_metrics.cpp character_surface.cpp)
# Posing by hand and keyed clips.
target_sources(skinning_viewer_lib PRIVATE main_window_posing.cpp rotation_gizmo.cpp)
target_link_libraries(skinning_viewer_lib PUBLIC skinning_core
  Qt6::Widgets Qt6::OpenGLWidgets Qt6::OpenGL Qt6::Concurrent GIF::GIF)
target_include_directories(skinning_viewer_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
skinning_warnings(skinning_viewer_lib)

add_executable(skinning-viewer main.cpp)
target_link_libraries(skinning-viewer PRIVATE skinning_viewer_lib skinning_arguments)
add_dependencies(skinning-viewer skinning_all_plugins)
skinning_warnings(skinning-viewer)

# GUI test: needs a display, so ctest runs it under xvfb-run (TOOLCHAIN.md). It
# drives the window in process and runs the real skinning-viewer binary for the
# command-line behaviour; the faulty test plugin is put on SKINNING_PLUGIN_PATH
# by the test itself (so running the executable by hand works the same).
if(SKINNING_BUILD_TESTS)
  find_program(XVFB_RUN xvfb-run)
  add_executable(test_viewer test_viewer.cpp test_viewer_command_line.cpp test_viewer_slice.cpp
    test_viewer_metrics.cpp test_viewer_surface.cpp)
  target_link_libraries(test_viewer PRIVATE skinning_viewer_lib skinning_evaluation skinning_test_support GTest::gtest)
  find_package(Qt6 REQUIRED COMPONENTS Test)
  target_sources(test_viewer PRIVATE test_viewer_posing.cpp)  # posing by hand (QTest drags)
  target_link_libraries(test_viewer PRIVATE Qt6::Test)
  skinning_warnings(test_viewer)
  target_compile_definitions(test_viewer PRIVATE SKINNING_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    SKINNING_VIEWER_BINARY="$<TARGET_FILE:skinning-viewer>" SKINNING_CLI_BINARY="$<TARGET_FILE:skinning>"
    SKINNING_FAULTY_PLUGIN_DIR="${SKINNING_FAULTY_PLUGIN_DIR}")
  add_dependencies(test_viewer skinning_all_plugins skinning-viewer skinning skinning_plugin_faulty)
  if(XVFB_RUN)
    # Two entries, so ctest -j can run the in-process and the command-line halves side by side.
    add_test(NAME viewer.window
      COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" $<TARGET_FILE:test_viewer> --gtest_filter=-ViewerCommandLine.*)
    add_test(NAME viewer.command_line
      COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" $<TARGET_FILE:test_viewer> --gtest_filter=ViewerCommandLine.*)
    set_tests_properties(viewer.window viewer.command_line PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=xcb" TIMEOUT 300)
  else()
    message(WARNING "xvfb-run not found: the viewer tests are not registered")
  endif()
  # The frame composer creates no widget: a plain test, no display needed.
  add_executable(test_frame_composer test_frame_composer.cpp test_frame_composer_slice.cpp)
  target_link_libraries(test_frame_composer PRIVATE skinning_viewer_lib skinning_test_support GTest::gtest_main)
  skinning_warnings(test_frame_composer)
  target_compile_definitions(test_frame_composer PRIVATE SKINNING_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}" SKINNING_FAULTY_PLUGIN_DIR="${SKINNING_FAULTY_PLUGIN_DIR}")
  add_dependencies(test_frame_composer skinning_all_plugins skinning_plugin_faulty)
  add_test(NAME viewer.frame_composer COMMAND test_frame_composer)
  # The metrics over time (metrics_timeline.h) are Qt-free: no display either.
  add_executable(test_metrics_timeline test_metrics_timeline.cpp)
  target_link_libraries(test_metrics_timeline PRIVATE skinning_viewer_lib GTest::gtest_main)
  skinning_warnings(test_metrics_timeline)
  target_compile_definitions(test_metrics_timeline PRIVATE SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}")
  add_dependencies(test_metrics_timeline skinning_all_plugins)
  add_test(NAME viewer.metrics_timeline COMMAND test_metrics_timeline)
endif()

# bench_viewer_frame: the viewer's per-frame CPU work (deform, colors, vertex buffer).
if(SKINNING_BUILD_BENCHMARKS)
  add_executable(bench_viewer_frame bench_viewer_frame.cpp)
  target_link_libraries(bench_viewer_frame PRIVATE skinning_viewer_lib benchmark::benchmark)
  skinning_warnings(bench_viewer_frame)
  target_compile_definitions(bench_viewer_frame PRIVATE SKINNING_SHARED_DATA_DIR="${SKINNING_SHARED_DATA_DIR}")
  add_dependencies(bench_viewer_frame skinning_all_plugins)
endif()
