#include "dcservo/scenario/log_constants.hpp"

#include <string>

#include "dcservo/scenario/scenario.hpp"

namespace dcservo::io {

nlohmann::json log_constants_json(const Scenario& sc) {
  const MotorParameters<double>& m = sc.motor_side;
  const Drivetrain<double>& g = sc.drivetrain;
  return {{"preset", std::string(enum_text(sc.preset))},
          {"resistance_ohm", m.resistance_ohm},
          {"inductance_h", m.inductance_h},
          {"torque_constant_nm_per_a", m.torque_constant_nm_per_a},
          {"backemf_constant_v_s_per_rad", m.backemf_constant_v_s_per_rad},
          {"voltage_limit_v", sc.motor.voltage_limit_v},
          {"rotor_inertia_kgm2", sc.inertia.rotor_inertia_kgm2},
          {"gear_ratio", g.gear_ratio},
          {"gear_efficiency", g.gear_efficiency},
          {"motor_efficiency", g.motor_efficiency},
          {"sensor_model", std::string(enum_text(sc.sensor.model))},
          {"sensor_mount", std::string(enum_text(sc.sensor.mount))},
          {"counts_per_rev", sc.sensor.encoder.counts_per_rev},
          {"counts_per_output_rev", sc.counts_per_output_rev()}};
}

}  // namespace dcservo::io
