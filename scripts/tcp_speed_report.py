"""Max TCP speed and acceleration over a simulated Level 1-3 run (every item of each
level, one seed), from the planned paths and from the simulated arm.

Run: MUJOCO_GL=egl PYTHONPATH=src python scripts/tcp_speed_report.py [--seed N] [--levels 1,2,3]

Planned: every move the gate accepted is re-planned with the speeds it sent (the
simulator's own UR-like profiles, ``lightgrasp.sim.trajectory``) and sampled every
2 ms; the TCP (between the pads) from our FK. Simulated: the TCP of the simulated arm
sampled every few physics steps while it executes a move, speed from finite
differences, acceleration as the change of the velocity averaged over 100 ms (and
20 ms): the position servos overshoot the planned acceleration step at the start of a
move for a few milliseconds.
"""

from __future__ import annotations

import argparse

import numpy as np

from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.robot import load_robot_config
from lightgrasp.config.task import load_task_config
from lightgrasp.config.world import load_world_config
from lightgrasp.geometry import pose_to_matrix
from lightgrasp.kinematics import arm_from_config, flange2tcp, forward
from lightgrasp.sim.trajectory import joint_path, linear_path

DT = 0.002


def _speed_acc(t: np.ndarray, P: np.ndarray, smooth: int = 1) -> tuple[float, float]:
    if len(P) < 4:
        return 0.0, 0.0
    v = np.diff(P, axis=0) / np.diff(t)[:, None]
    if smooth > 1:
        k = np.ones(smooth) / smooth
        v = np.stack([np.convolve(v[:, j], k, mode="valid") for j in range(3)], axis=1)
        t = t[: len(v) + 1]
    a = np.linalg.norm(np.diff(v, axis=0), axis=1) / np.diff(t)[1 : len(v)]
    return float(np.linalg.norm(v, axis=1).max()), float(a.max()) if len(a) else 0.0


def planned(ev: dict, model, f2t: np.ndarray, rc) -> tuple[float, float]:
    """Max TCP speed / acceleration of one accepted move, re-planned and sampled."""
    v, a = float(ev["speed"]), float(ev["acceleration"])
    if ev["command"] == "move_j":
        Q, _ = joint_path(np.asarray(ev["q_start"]), np.asarray(ev["q"]), v, a, DT)
        Q = np.vstack([ev["q_start"], Q])
        P = np.array([(forward(q, model) @ f2t)[:3, 3] for q in Q])
    else:
        T0, T1 = (
            pose_to_matrix(np.asarray(ev["flange_start"])),
            pose_to_matrix(np.asarray(ev["flange"])),
        )
        s = rc.speeds
        times, poses = linear_path(T0, T1, speed=v, acceleration=a, rot_speed=s.joint_rad_s,
                                   rot_acceleration=s.joint_acc_rad_s2, dt=DT)  # fmt: skip
        P = np.array([(T0 @ f2t)[:3, 3]] + [(T @ f2t)[:3, 3] for T in poses])
    t = DT * np.arange(len(P))
    return _speed_acc(t, P)


def _only_during_arm_moves(arm, flag: list[bool]) -> None:
    """Set ``flag[0]`` while the simulated arm executes a move (the base's own motion
    and the gripper's squeeze are not arm moves)."""
    for name in ("move_j", "move_l"):
        inner = getattr(arm, name)

        def wrapped(*a, _inner=inner, **kw):
            flag[0] = True
            try:
                return _inner(*a, **kw)
            finally:
                flag[0] = False

        setattr(arm, name, wrapped)


def run_level(level: int, seed: int, configs: tuple) -> dict[str, float]:
    from lightgrasp.bench.simtask import build_sim_task
    from lightgrasp.sim import make_scene

    rc, tc, wc, cat = configs
    model = arm_from_config(rc.arm)
    f2t = flange2tcp(rc)
    scene = make_scene(level, seed, cat, wc)
    samples: list[tuple[float, np.ndarray]] = []
    outcomes = []
    moving = [False]
    with build_sim_task(rc, tc, wc, cat, scene) as st:
        _only_during_arm_moves(st.world.arm, moving)
        st.world.add_step_hook(
            lambda w: moving[0] and samples.append((w.sim_time, (w.arm.flange_pose() @ f2t)[:3, 3]))
        )
        for item in [it.name for it in scene.items]:
            outcomes.append(st.task.run_item(item).outcome.value)
        moves = [e for e in st.log.events if e["kind"] == "gate" and e["verdict"] == "accepted"]
    plan = [planned(e, model, f2t, rc) for e in moves]
    t = np.array([s[0] for s in samples])
    P = np.array([s[1] for s in samples])
    keep = np.concatenate([[True], np.diff(t) > 0])
    # one series per move: drop the jumps between moves (samples more than 2 steps apart)
    gaps = np.concatenate([[False], np.diff(t) > 0.05])
    step = float(np.median(np.diff(t[keep])))
    sim_v = sim_a = sim_a20 = 0.0
    for seg in np.split(np.arange(len(t)), np.nonzero(gaps)[0]):
        seg = seg[keep[seg]]
        v, _ = _speed_acc(t[seg], P[seg])
        _, a100 = _speed_acc(t[seg], P[seg], smooth=max(int(round(0.1 / step)), 1))
        _, a20 = _speed_acc(t[seg], P[seg], smooth=max(int(round(0.02 / step)), 1))
        sim_v, sim_a, sim_a20 = max(sim_v, v), max(sim_a, a100), max(sim_a20, a20)
    return {
        "moves": len(moves),
        "plan_v": max(p[0] for p in plan),
        "plan_a": max(p[1] for p in plan),
        "sim_v": sim_v,
        "sim_a": sim_a,
        "sim_a20": sim_a20,
        "delivered": f"{outcomes.count('delivered')}/{len(outcomes)}",
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--levels", default="1,2,3")
    args = p.parse_args(argv)
    configs = (load_robot_config(), load_task_config(), load_world_config(),
               load_item_catalogue())  # fmt: skip
    print(
        "| level | moves | planned max TCP m/s | planned max m/s^2 | simulated max m/s "
        "| simulated max m/s^2 (100 ms / 20 ms mean) | delivered |"
    )
    print("|---|---|---|---|---|---|---|")
    worst = [0.0, 0.0]
    for level in (int(x) for x in args.levels.split(",")):
        r = run_level(level, args.seed, configs)
        worst = [max(worst[0], r["plan_v"]), max(worst[1], r["plan_a"])]
        print(
            f"| {level} | {r['moves']} | {r['plan_v']:.3f} | {r['plan_a']:.3f} | "
            f"{r['sim_v']:.3f} | {r['sim_a']:.3f} / {r['sim_a20']:.3f} | {r['delivered']} |",
            flush=True,
        )
    ok = worst[0] <= 0.25 + 1e-9 and worst[1] <= 0.5 + 1e-9
    print(
        f"planned over every move: max {worst[0]:.3f} m/s (<= 0.25), {worst[1]:.3f} m/s^2 "
        f"(<= 0.5): {'ok' if ok else 'OVER'}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
