#include "dcservo/lab/plant_summary.hpp"

#include <cstdio>

namespace dcservo::io {

PlantSummary plant_summary(const Scenario& sc) {
  const MotorParameters<double>& m = sc.motor;
  PlantSummary p;
  p.preset = std::string(enum_text(sc.preset));
  p.gear_ratio = sc.drivetrain.gear_ratio;
  p.inertia_kgm2 = m.inertia_kgm2;
  p.viscous_nm_s_per_rad = m.viscous_friction_nm_s_per_rad;
  p.a_per_s = m.first_order_a_per_s();
  p.b_rad_per_s2_per_v = m.first_order_b_rad_per_s2_per_v();
  p.k_rad_per_v_s = p.b_rad_per_s2_per_v / p.a_per_s;
  p.tau_s = 1.0 / p.a_per_s;
  p.electrical_time_constant_s = m.inductance_h / m.resistance_ohm;
  p.voltage_limit_v = m.voltage_limit_v;
  const double stall = m.torque_constant_nm_per_a * m.voltage_limit_v / m.resistance_ohm;
  p.stall_torque_nm = stall;
  const double damping = m.torque_constant_nm_per_a * m.backemf_constant_v_s_per_rad / m.resistance_ohm +
                         m.viscous_friction_nm_s_per_rad;
  const double free = stall - m.coulomb_friction_nm;
  p.no_load_speed_rad_per_s = free > 0.0 ? free / damping : 0.0;
  p.backlash_rad = sc.drivetrain.backlash_rad;
  if (const Compliance<double> c = sc.compliance(); c.active())
    p.resonance_hz = c.resonance_rad_per_s(m.inertia_kgm2) / 6.283185307179586;
  p.counts_per_output_rev = sc.sensor.model == SensorModel::encoder ? sc.counts_per_output_rev() : 0;
  p.nominal_a_per_s = sc.nominal.first_order_a_per_s();
  p.nominal_b_rad_per_s2_per_v = sc.nominal.first_order_b_rad_per_s2_per_v();
  return p;
}

nlohmann::json plant_summary_json(const PlantSummary& p) {
  nlohmann::json j;
  j["preset"] = p.preset;
  j["gear_ratio"] = p.gear_ratio;
  j["j_eq_kgm2"] = p.inertia_kgm2;
  j["b_eq_nm_s_per_rad"] = p.viscous_nm_s_per_rad;
  j["a_per_s"] = p.a_per_s;
  j["b_rad_per_s2_per_v"] = p.b_rad_per_s2_per_v;
  j["k_rad_per_v_s"] = p.k_rad_per_v_s;
  j["tau_s"] = p.tau_s;
  j["electrical_time_constant_s"] = p.electrical_time_constant_s;
  j["voltage_limit_v"] = p.voltage_limit_v;
  j["stall_torque_nm"] = p.stall_torque_nm;
  j["no_load_speed_rad_per_s"] = p.no_load_speed_rad_per_s;
  j["no_load_speed_rpm"] = p.no_load_speed_rad_per_s * 60.0 / 6.283185307179586;
  j["backlash_rad"] = p.backlash_rad;
  j["resonance_hz"] = p.resonance_hz ? nlohmann::json(*p.resonance_hz) : nlohmann::json(nullptr);
  if (p.counts_per_output_rev > 0) j["counts_per_output_rev"] = p.counts_per_output_rev;
  j["nominal_a_per_s"] = p.nominal_a_per_s;
  j["nominal_b_rad_per_s2_per_v"] = p.nominal_b_rad_per_s2_per_v;
  return j;
}

std::string plant_summary_text(const PlantSummary& p) {
  char buf[2048], resonance[64] = "none (rigid drive)";
  if (p.resonance_hz) std::snprintf(resonance, sizeof resonance, "%.6g Hz (compliant drive)", *p.resonance_hz);
  std::snprintf(buf, sizeof buf,
                "preset %s, gear ratio %.6g (output shaft)\n"
                "J_eq  %.6g kg·m²       b_eq %.6g N·m·s/rad\n"
                "A     %.6g 1/s         B    %.6g rad/s²/V\n"
                "K     %.6g rad/(V·s)   tau  %.6g s   (omega/V = K/(tau s + 1))\n"
                "L/R   %.6g s\n"
                "at V_max = %.6g V: stall torque %.6g N·m, no-load speed %.6g rad/s (%.6g rpm)\n"
                "backlash %.6g rad, resonance %s\n"
                "nominal (design) A %.6g 1/s, B %.6g rad/s²/V\n",
                p.preset.c_str(), p.gear_ratio, p.inertia_kgm2, p.viscous_nm_s_per_rad, p.a_per_s,
                p.b_rad_per_s2_per_v, p.k_rad_per_v_s, p.tau_s, p.electrical_time_constant_s, p.voltage_limit_v,
                p.stall_torque_nm, p.no_load_speed_rad_per_s, p.no_load_speed_rad_per_s * 60.0 / 6.283185307179586,
                p.backlash_rad, resonance, p.nominal_a_per_s,
                p.nominal_b_rad_per_s2_per_v);
  std::string out = buf;
  if (p.counts_per_output_rev > 0) out += "encoder: " + std::to_string(p.counts_per_output_rev) + " counts per output turn\n";
  return out;
}

}  // namespace dcservo::io
