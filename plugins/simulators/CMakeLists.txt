# Simulator sources for noise processes (random walk, Gauss-Markov, integrated random walk, ARMA)
# and `model_source`, which draws any model written in the docs/models.md syntax. All of them go
# through the estimation library's Simulator, so that a graph states one model for simulation and
# filtering and both agree on its discretization.
sensorflow_add_plugin(simulators SOURCES simulators_plugin.cpp)
target_link_libraries(simulators PRIVATE sensorflow::estimation_compiled)
