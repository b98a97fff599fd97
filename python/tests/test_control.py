"""mobimo.control against independent truths: the mecanum maps against Eq. A.1 (seed Appendix
A.2) written here in NumPy, the SE(2) integration against fine Euler steps, the noise-free
simulated base against that integration, and a tracked run whose wheel speeds, recomputed here
from the trajectory by Eq. A.1, never exceed the limit."""
import numpy as np
import pytest

import mobimo
from mobimo import control

R, A, B = 0.0925, 0.268, 0.378


def eq_a1(twist, r=R, a=A, b=B):
    """Eq. A.1: wheel angular speeds of a base twist (x_dot, y_dot, theta_dot)."""
    j = np.array([[1, 1, a + b], [1, -1, -(a + b)], [1, 1, -(a + b)], [1, -1, a + b]])
    return j @ np.asarray(twist) / r


def euler_integrate(pose, twist, dt, steps=20000):
    x, y, th = pose
    h = dt / steps
    for _ in range(steps):
        c, s = np.cos(th), np.sin(th)
        x += h * (c * twist[0] - s * twist[1])
        y += h * (s * twist[0] + c * twist[1])
        th += h * twist[2]
    return np.array([x, y, th])


def polyline_distance(points, p):
    best = np.inf
    for a, b in zip(points[:-1], points[1:]):
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
        best = min(best, np.linalg.norm(a + t * (b - a) - p))
    return best


def quiet_noise():
    noise = control.NoiseParams(seed=3)
    noise.velocity = noise.slip = noise.localisation_xy = noise.localisation_theta = 0.0
    return noise


def test_wheel_speeds_are_eq_a1():
    p = control.MecanumParams()
    assert (p.wheel_radius, p.half_track, p.half_wheelbase) == (R, A, B)
    rng = np.random.default_rng(1)
    for twist in rng.normal(size=(20, 3)):
        np.testing.assert_allclose(control.wheel_speeds(p, twist), eq_a1(twist), rtol=1e-12)
    other = control.MecanumParams(wheel_radius=0.05, half_track=0.2, half_wheelbase=0.3)
    np.testing.assert_allclose(control.wheel_speeds(other, [0.1, -0.2, 0.3]),
                               eq_a1([0.1, -0.2, 0.3], 0.05, 0.2, 0.3), rtol=1e-12)


def test_base_twist_is_the_least_squares_inverse():
    p = control.MecanumParams()
    j = np.array([[1, 1, A + B], [1, -1, -(A + B)], [1, 1, -(A + B)], [1, -1, A + B]]) / R
    rng = np.random.default_rng(2)
    for speeds in rng.normal(size=(20, 4)) * 5:
        np.testing.assert_allclose(control.base_twist(p, speeds), np.linalg.pinv(j) @ speeds,
                                   atol=1e-12)
    twist = np.array([0.3, -0.1, 0.4])
    np.testing.assert_allclose(control.base_twist(p, eq_a1(twist)), twist, atol=1e-12)


def test_limit_twist_keeps_the_direction_and_caps_the_rim_speed():
    p = control.MecanumParams()
    fast = np.array([2.0, 1.0, 1.5])
    limited, scale = control.limit_twist(p, fast)
    assert 0 < scale < 1
    np.testing.assert_allclose(limited, scale * fast, rtol=1e-12)
    assert np.max(np.abs(R * eq_a1(limited))) == pytest.approx(p.max_wheel_speed, rel=1e-9)
    slow, one = control.limit_twist(p, [0.1, 0.0, 0.0])
    assert one == 1.0 and slow[0] == 0.1


def test_integrate_twist_is_exact_on_se2():
    for twist in ([0.4, 0.1, 0.0], [0.3, -0.2, 0.8], [0.0, 0.0, -1.2]):
        pose = np.array([1.0, -2.0, 0.7])
        np.testing.assert_allclose(control.integrate_twist(pose, twist, 1.5),
                                   euler_integrate(pose, twist, 1.5), atol=1e-4)
    assert control.wrap_angle(3 * np.pi / 2) == pytest.approx(-np.pi / 2)
    # the error of a target seen from a pose is in the base frame
    np.testing.assert_allclose(control.pose_error([0, 0, np.pi / 2], [0, 1, np.pi / 2]),
                               [1, 0, 0], atol=1e-12)


def test_noise_free_base_follows_the_command():
    base = control.SimulatedBase(quiet_noise(), control.MecanumParams(), [1.0, 2.0, 0.3])
    command = np.array([0.2, 0.1, 0.3])
    executed = base.step(command, 0.5)
    np.testing.assert_allclose(executed, command, atol=1e-12)
    np.testing.assert_allclose(base.pose, euler_integrate([1.0, 2.0, 0.3], command, 0.5),
                               atol=1e-4)
    np.testing.assert_allclose(base.estimate, base.pose, atol=1e-12)
    np.testing.assert_allclose(base.wheel_speeds, eq_a1(command), rtol=1e-12)
    base.brake()
    assert not base.wheel_speeds.any()


def test_noisy_base_is_deterministic_for_a_seed():
    def run(seed):
        base = control.SimulatedBase(control.NoiseParams(seed=seed), control.MecanumParams(),
                                     [0, 0, 0])
        for _ in range(50):
            base.step([0.3, 0.0, 0.2], 0.05)
        return base.pose, base.estimate
    a, b, c = run(5), run(5), run(6)
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.allclose(a[0], c[0])
    assert not np.allclose(a[0], a[1])  # the estimate carries the localisation error


def test_tracked_run_reaches_the_goal_within_the_wheel_limit():
    path = np.array([[0, 0, 0], [2, 0, 0], [2, 1.5, np.pi / 2]])
    waypoints = control.densify_path(path, 0.1, 0.1)
    steps = np.linalg.norm(np.diff(waypoints[:, :2], axis=0), axis=1)
    assert steps.max() <= 0.1 + 1e-12 and np.allclose(waypoints[-1], path[-1])
    params = control.TrackerParams()
    base = control.SimulatedBase(quiet_noise(), control.MecanumParams(), path[0])
    result = control.track_path(waypoints, base, params, 60.0)
    assert result.arrived and not result.interrupted
    goal = path[-1]
    assert np.linalg.norm(result.final_pose[:2] - goal[:2]) == pytest.approx(result.final_error_m)
    assert result.final_error_m <= params.goal_lin and result.final_error_rad <= params.goal_rot
    traj = result.trajectory
    np.testing.assert_allclose(traj[0], path[0])
    np.testing.assert_allclose(traj[-1], result.final_pose)
    assert result.duration_s == pytest.approx((len(traj) - 1) * params.dt)
    # body twist of every step recovered from the poses, then Eq. A.1: the rim speed limit holds
    rim = []
    for p, q in zip(traj[:-1], traj[1:]):
        dth = control.wrap_angle(q[2] - p[2])
        c, s = np.cos(p[2]), np.sin(p[2])
        local = np.array([[c, s], [-s, c]]) @ (q[:2] - p[:2])
        if abs(dth) > 1e-9:  # exact inverse of the constant-twist arc
            k = dth / (2 * np.sin(dth / 2))
            rot = np.array([[np.cos(dth / 2), np.sin(dth / 2)], [-np.sin(dth / 2), np.cos(dth / 2)]])
            local = k * rot @ local
        rim.append(np.max(np.abs(R * eq_a1([*local / params.dt, dth / params.dt]))))
    assert max(rim) <= control.MecanumParams().max_wheel_speed + 1e-6
    assert max(rim) == pytest.approx(result.max_wheel_rim_speed, rel=1e-6)
    # the reported tracking error is the largest distance of the trajectory from the path
    distances = [polyline_distance(path[:, :2], t[:2]) for t in traj]
    assert max(distances) == pytest.approx(result.max_tracking_error_m, abs=1e-9)
    assert control.distance_to_path(path, traj[len(traj) // 2][:2]) == pytest.approx(
        distances[len(traj) // 2], abs=1e-12)


def test_tracker_stops_at_the_goal():
    tracker = control.WaypointTracker(np.array([[1.0, 0.0, 0.0]]))
    command = tracker.update([0.0, 0.0, 0.0])
    assert command[0] > 0 and not tracker.arrived and tracker.target == 0
    np.testing.assert_array_equal(tracker.update([1.0, 0.0, 0.0]), np.zeros(3))
    assert tracker.arrived


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="waypoints"):
        control.WaypointTracker(np.zeros((3, 2)))
    with pytest.raises((ValueError, RuntimeError)):
        control.WaypointTracker(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="path"):
        control.densify_path(np.zeros((2, 4)))
