"""The simulated arm respects the commanded speed and acceleration (issue 5 invariant):
measured flange speed and acceleration along a moveL stay within the configured limits."""

import numpy as np

from lightgrasp.kinematics import arm_from_config, forward


def test_move_l_speed_and_acceleration_stay_within_limits(configs) -> None:
    from lightgrasp.sim import SimWorld, make_scene

    rc, _tc, wc, cat = configs
    scene = make_scene(1, 3, cat, wc, items=["soup_can"])
    model = arm_from_config(rc.arm)
    samples: list[tuple[float, np.ndarray]] = []
    with SimWorld(rc, wc, cat, scene) as world:
        world.add_step_hook(
            lambda w: samples.append((w.sim_time, forward(w.arm.joint_positions(), model)[:3, 3]))
        )
        start = world.arm.flange_pose()
        target = start.copy()
        target[:3, 3] += np.array([0.10, 0.15, -0.20])  # 0.27 m straight line
        v, a = rc.speeds.linear_m_s, rc.speeds.linear_acc_m_s2
        res = world.arm.move_l(target, speed=v, acceleration=a)
    assert res.completed
    t = np.array([s[0] for s in samples])
    p = np.array([s[1] for s in samples])
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(t)
    assert speed.max() <= v * 1.05, speed.max()
    assert speed.max() >= v * 0.8  # it did reach cruise speed (the profile is not trivial)
    acc = np.abs(np.diff(speed)) / np.diff(t)[1:]
    # finite differences of a sampled profile are noisy: compare a smoothed acceleration
    kernel = np.ones(5) / 5
    assert np.convolve(acc, kernel, mode="valid").max() <= a * 1.5
