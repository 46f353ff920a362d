# The SDK as an outside project sees it: install this build into a temporary
# prefix, build docs/examples/out_of_tree_plugin against it and run its tests
# (its own suite and `skinning test-plugin` on its module); then the same
# against the .deb from cpack, unpacked into a scratch root.
find_program(CPACK_PROGRAM cpack HINTS ${CMAKE_COMMAND}/..)
add_test(NAME sdk.out_of_tree_example
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_sdk.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND}
          ${CMAKE_CTEST_COMMAND} ${CPACK_PROGRAM})
set_tests_properties(sdk.out_of_tree_example PROPERTIES
  ENVIRONMENT "SKINNING_SHARED_DATA=${SKINNING_SHARED_DATA_DIR}" TIMEOUT 900 RUN_SERIAL TRUE)
