# Identification: the analysis library (Allan deviation, noise-term fit, AR/ARMA estimation,
# diagnostics) and the `identification` plugin, whose sinks (`allan`, `arma`) write the
# identified models as parameter files in the docs/models.md syntax that estimator blocks read.
add_subdirectory(analysis)
sensorflow_add_plugin(identification
  SOURCES sinks/identification_plugin.cpp sinks/arma_model_file.cpp
  LIBRARIES sensorflow::identification_analysis sensorflow::estimation_compiled
            tomlplusplus::tomlplusplus)
