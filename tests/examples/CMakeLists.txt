# The out-of-tree plugin examples (examples/custom_block, examples/estimation_block) built and run
# against an installation of this build, as their READMEs tell a block author to. Each installs the
# build, so it needs the build to be complete: ctest runs after `cmake --build` (as CI does).
set(example_args ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER}
  $<CONFIG>)

add_test(NAME example_custom_block_out_of_tree
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_example.sh ${example_args})
add_test(NAME example_estimation_block_out_of_tree
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/estimation_block_example.sh ${example_args})
set_tests_properties(example_custom_block_out_of_tree example_estimation_block_out_of_tree
  PROPERTIES
  LABELS example
  TIMEOUT 300
  PROCESSORS 2)
