# Deterministic corrections (paper section 2.1) and the temperature calibration fit (section 2.2).
# toml++ (header-only, already a dependency of the runtime) reads the calibration files that the
# polyfit sink writes, so that their errors carry the file's line and column like graph errors do.
sensorflow_add_plugin(corrections
  SOURCES corrections_plugin.cpp calibration_file.cpp
  LIBRARIES tomlplusplus::tomlplusplus)
