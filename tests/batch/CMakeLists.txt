# `sensorflow batch` end to end: failure isolation, sweeps, kill -9 and --resume.
add_test(NAME batch_tests COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_tests.sh $<TARGET_FILE:sensorflow>)
