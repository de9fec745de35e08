"""02_your_own_loop — the adaptive SMC in a hardware-style loop, one sample at a time.

Every period: read the sensor, step the controller, write the voltage. A
simulated QUBE-Servo 2 with its encoder stands in for the motor; replace
`Hardware` with your driver.

    PYTHONPATH=build/python /usr/bin/python3 examples/02_your_own_loop.py
"""
import math
import sys

import dcservo

TS = 1e-3  # controller period [s]


class Hardware:
    """Stand-in for the real motor: an encoder to read, an amplifier to write."""

    def __init__(self):
        self.plant = dcservo.DcMotor(dcservo.qube_servo_2("disk"), substeps=10)
        self.encoder = dcservo.EncoderSensor(counts_per_rev=2048)

    def read_sensor(self) -> dcservo.Measurement:
        return self.encoder.sample(self.plant.state, TS)

    def write_voltage(self, v: float) -> None:
        self.plant.step(v, TS)  # hold v for one period


hw = Hardware()
controller = dcservo.SlidingModeController(type="smc-adaptive", c=20.0, r=0.5, alpha=20.0, rho_min=20.0)
reference = dcservo.Reference.sine(amplitude_rad=math.pi / 2, frequency_hz=0.5)

previous_v, sum_sq, samples = 0.0, 0.0, 5000
print(f"{'t [s]':>6s} {'theta_d':>10s} {'theta':>10s} {'v [V]':>8s} {'A^':>8s} {'B^':>8s} {'rho':>8s}")
for k in range(samples):
    t = k * TS
    m = hw.read_sensor()                                          # 1. read
    r = reference.evaluate(t)
    command = controller.update(m, r, previous_v, TS)             # 2. step the controller
    v = dcservo.limit_voltage(command, 5.0).voltage_v             #    clamp to ±5 V
    hw.write_voltage(v)                                           # 3. write
    previous_v = v
    sum_sq += (r.angle_rad - m.angle_rad) ** 2
    if k % 500 == 0:
        print(f"{t:6.2f} {r.angle_rad:10.4f} {m.angle_rad:10.4f} {v:8.3f} "
              f"{controller.a_hat_per_s:8.2f} {controller.b_hat:8.1f} {controller.rho:8.1f}")

rms_deg = math.degrees(math.sqrt(sum_sq / samples))
print(f"\nRMS error (measured angle) {rms_deg:.3f} deg")
sys.exit(0 if rms_deg < 5.0 else 1)  # the paper's bound for the sine cases
