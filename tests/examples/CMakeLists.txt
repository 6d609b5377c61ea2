# The out-of-tree plugin example (examples/custom_block) built and run against an installation of
# this build, as its README tells a block author to. It installs the build, so it needs the build
# to be complete: ctest runs after `cmake --build` (as CI does).
add_test(NAME example_custom_block_out_of_tree
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_example.sh
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER} $<CONFIG>)
set_tests_properties(example_custom_block_out_of_tree PROPERTIES
  LABELS example
  TIMEOUT 180
  PROCESSORS 2)
