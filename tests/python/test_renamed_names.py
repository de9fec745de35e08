"""One name per quantity (docs/names.md): each Python attribute and keyword renamed
to its public name refuses its old name with an error that names the new one."""
from __future__ import annotations

import re

import pytest

import dcservo

# (what builds an object, old attribute, new attribute): CHANGELOG.md's table.
RENAMED_ATTRIBUTES = [
    (lambda: dcservo.SlidingModeController(), "a_hat", "a_hat_per_s"),
    (lambda: dcservo.SlidingModeController(), "load_estimate", "d_hat_rad_per_s2"),
    (lambda: dcservo.SlidingModeController(), "e1", "e1_rad"),
    (lambda: dcservo.SlidingModeController(), "e2", "e2_rad_per_s"),
    (lambda: dcservo.SlidingModeController(), "mode", "type"),
    (lambda: dcservo.RlsEstimator(), "a_hat", "a_hat_per_s"),
    (lambda: dcservo.PidController(), "e1", "e1_rad"),
    (lambda: dcservo.PidController(), "e2", "e2_rad_per_s"),
    (lambda: dcservo.LqrController(), "e1", "e1_rad"),
    (lambda: dcservo.LqrController(), "e2", "e2_rad_per_s"),
    (lambda: dcservo.LqrController(), "nominal_b", "nominal_b_rad_per_s2_per_v"),
    (lambda: dcservo.controller(type="pid"), "e1", "e1_rad"),
    (lambda: dcservo.controller(type="lqr"), "e2", "e2_rad_per_s"),
    (lambda: dcservo.qube_servo_2("disk"), "first_order_b", "first_order_b_rad_per_s2_per_v"),
]


@pytest.mark.parametrize("make, old, new", RENAMED_ATTRIBUTES,
                         ids=[f"{old}->{new}" for _, old, new in RENAMED_ATTRIBUTES])
def test_an_old_attribute_raises_naming_the_new_one(make, old, new):
    obj = make()
    with pytest.raises(AttributeError, match=rf"\.{re.escape(old)} is renamed: \.{re.escape(new)}\b"):
        getattr(obj, old)
    assert not hasattr(obj, old)
    getattr(obj, new)  # the new one reads


def test_the_new_attributes_read_the_old_values():
    smc = dcservo.SlidingModeController()
    assert smc.estimate == (smc.a_hat_per_s, smc.b_hat)
    assert smc.d_hat_rad_per_s2 == 0.0  # the paper's estimator has no load estimate
    rls = dcservo.RlsEstimator()
    assert rls.estimate == (rls.a_hat_per_s, rls.b_hat)
    lqr = dcservo.LqrController()
    assert lqr.nominal_b_rad_per_s2_per_v == pytest.approx(dcservo.qube_servo_2("none").first_order_b_rad_per_s2_per_v)


def test_the_old_encoder_keyword_raises_naming_the_new_one():
    with pytest.raises(TypeError, match=r"EncoderSensor\(cutoff_rad_per_s=\.\.\.\) is renamed: "
                                        r"EncoderSensor\(velocity_cutoff_rad_per_s=\.\.\.\)"):
        dcservo.EncoderSensor(cutoff_rad_per_s=50.0)
    with pytest.raises(TypeError, match="velocity_cutoff_rad_per_s"):
        dcservo.EncoderSensor(2048, cutoff_rad_per_s=50.0)
    with pytest.raises(TypeError, match="unexpected keyword argument 'cutoff'"):
        dcservo.EncoderSensor(cutoff=50.0)
    a = dcservo.EncoderSensor(velocity_cutoff_rad_per_s=80.0)
    b = dcservo.EncoderSensor(2048, 80.0)
    motor = dcservo.DcMotor(dcservo.qube_servo_2("none"))
    for _ in range(20):
        motor.step(2.0, 1e-3)
        assert a.sample(motor, 1e-3).velocity_rad_per_s == b.sample(motor, 1e-3).velocity_rad_per_s


def test_the_old_lqr_design_key_raises_naming_the_new_one():
    from dcservo import linear
    lqr = dcservo.LqrController()
    d = {"gain": lqr.gain, "nominal_a_per_s": lqr.nominal_a_per_s, "nominal_b": lqr.nominal_b_rad_per_s2_per_v}
    with pytest.raises(KeyError, match="nominal_b_rad_per_s2_per_v"):
        linear.lqr_design_loop(d)
