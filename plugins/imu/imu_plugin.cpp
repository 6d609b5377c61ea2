// 3-axis IMU blocks: calibration fit and correction, attitude estimation.
#include "axis_correction.hpp"
#include "axis_sign_check.hpp"
#include "complementary_filter.hpp"
#include "field_alignment_fit.hpp"
#include "gyro_scale_fit.hpp"
#include "imu_simulator.hpp"
#include "mekf_attitude.hpp"
#include "mekf_smoother.hpp"
#include "sphere_fit_sink.hpp"

using namespace sensorflow::imu;

SENSORFLOW_PLUGIN("imu", sensorflow::block<SphereFit>(), sensorflow::block<AxisCorrection>(),
                  sensorflow::block<ComplementaryAttitude>(), sensorflow::block<AxisSignCheck>(),
                  sensorflow::block<ImuSimulator>(), sensorflow::block<MekfAttitude>(),
                  sensorflow::block<GyroScaleFit>(), sensorflow::block<MekfSmoother>(),
                  sensorflow::block<FieldAlignmentFit>())
