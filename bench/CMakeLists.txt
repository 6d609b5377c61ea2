# Every benchmark may include bench/common/ (the shared harness: timing, barriers, consumers).
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
sensorflow_add_subfolders()
