// Everything a block author needs: include this one header.
#pragma once

#include "sensorflow/block.hpp"
#include "sensorflow/missing.hpp"
#include "sensorflow/output_file.hpp"
#include "sensorflow/plugin.hpp"
#include "sensorflow/simulated_recording.hpp"
#include "sensorflow/version.hpp"
