# The gyro correction chain end to end through scripts/gyro/run.sh and tradeoff.sh
# (graphs/gyro/): calibrate -> identify -> correct -> figures on a shortened scenario.
add_test(NAME gyro_chain_tests
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gyro_chain_tests.sh $<TARGET_FILE:sensorflow>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(gyro_chain_tests PROPERTIES TIMEOUT 300)
