add_executable(sensorflow main.cpp batch_command.cpp analysis_commands.cpp
  interrupt_watchdog.cpp)
target_link_libraries(sensorflow PRIVATE sensorflow::runtime CLI11::CLI11)
# The command lives in bin/ of the build tree, as when installed, so that it finds the plugin
# folder by the same relative path in both places.
set_target_properties(sensorflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
sensorflow_strict_warnings(sensorflow)
install(TARGETS sensorflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
