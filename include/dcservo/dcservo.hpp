// dcservo/dcservo.hpp — the whole header-only numeric core in one include:
// plant, sensors, references, PID, LQR, RLS with multiple forgetting factors,
// the robust estimator, fixed- and self-tuning-ρ sliding mode control, the
// closed loop and its figures of merit (docs/model.md). The C++ standard
// library only: it builds on a microcontroller.
//
// Not included: dcservo/continuous_riccati.hpp (the LQR gain design, run at
// configuration time; needs Eigen, CMake component `riccati`) and the edge
// headers: dcservo/{scenario,run,paper,sweep,os,options}/* (scenario files and
// results, component `io`) and dcservo/lab/* (component `lab`).
#pragma once

#include "dcservo/all_finite.hpp"
#include "dcservo/any_sensor.hpp"
#include "dcservo/closed_loop.hpp"
#include "dcservo/control_input.hpp"
#include "dcservo/control_step.hpp"
#include "dcservo/controller.hpp"
#include "dcservo/current_limit.hpp"
#include "dcservo/datasheet_motor.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/divergence.hpp"
#include "dcservo/driver.hpp"
#include "dcservo/drivetrain.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/estimator.hpp"
#include "dcservo/figures.hpp"
#include "dcservo/gaussian_noise.hpp"
#include "dcservo/hardware_interface.hpp"
#include "dcservo/hardware_loop.hpp"
#include "dcservo/hybrid_zoh.hpp"
#include "dcservo/ideal_sensor.hpp"
#include "dcservo/inline.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/matrix_exponential.hpp"
#include "dcservo/measurement.hpp"
#include "dcservo/metrics.hpp"
#include "dcservo/motion_profile.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/move_figures.hpp"
#include "dcservo/parameter_estimate.hpp"
#include "dcservo/parameter_fields.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/reference_table.hpp"
#include "dcservo/rls_multi_forgetting.hpp"
#include "dcservo/robust_estimator.hpp"
#include "dcservo/robust_estimator_fields.hpp"
#include "dcservo/sample_record.hpp"
#include "dcservo/self_tuning.hpp"
#include "dcservo/sensor_faults.hpp"
#include "dcservo/sliding_mode.hpp"
#include "dcservo/voltage_limiter.hpp"
