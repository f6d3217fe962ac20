"""
Missions for a pool or a harbour (issue 24): references that start from the vehicle's pose.

Station keeping, waypoints, the ellipse scaled and moved to the current pose; the "no step at
the start" property: x_d at the first odometry equals the vehicle's pose, x_d_dot = 0.
"""

import math
from pathlib import Path
import re

import numpy as np
import pytest
from ros_param_file import params_for_node
from rov_bringup.graph import controller_parameters, ros_argument
import rov_control
from rov_control.core import ControllerCore
from rov_control.reference import (
    EllipseReference,
    load_waypoints,
    make_reference,
    parse_waypoints,
    PoseAnchoredReference,
    StationKeepingReference,
    WaypointReference,
)
from rov_eval import closed_loop
from rov_model.model import ModelParameters
from rov_msgs_py import msg, qos
from rov_msgs_py.topics import REFERENCE_PATH
from rov_scenario.scenario import load_scenario, scenario_from_dict, ScenarioError
from test_control_node import Harness
import yaml

CONFIG = Path(rov_control.__file__).with_name('config') / 'controller.yaml'
PARAMS = ModelParameters.from_yaml()
U_MAX = 3500.0
START = (2.0, -1.0, 0.3)
ELLIPSE = {
    'type': 'ellipse',
    'center_x': 0.0,
    'center_y': 0.0,
    'semi_axis_x': 30.0,
    'semi_axis_y': 20.0,
    'period_s': 120.0,
    'heading': 'tangent',
    'ramp_s': 10.0,
}
WAYPOINTS = {
    'type': 'waypoints',
    'waypoints': [[6.0, -1.0, None, 0.5], [6.0, 3.0, 1.0, 0.25]],
    'turn_rate': 0.1,
}


def core_with(reference: dict) -> ControllerCore:
    """Return a controller from controller.yaml with the scenario's reference block."""
    return ControllerCore.from_param_dict(params_for_node(CONFIG), PARAMS, U_MAX, reference)


def central(fun, t, h=1e-4):
    return (fun(t + h) - fun(t - h)) / (2.0 * h)


@pytest.mark.parametrize(
    'block',
    [
        {'type': 'station_keeping'},
        WAYPOINTS,
        dict(ELLIPSE, from_current_pose=True),
        dict(ELLIPSE, from_current_pose=True, scale=0.1),
    ],
    ids=['station_keeping', 'waypoints', 'ellipse_from_pose', 'ellipse_scaled'],
)
def test_no_step_at_the_start(block):
    core = core_with(block)
    out = core.step(0.0, np.array(START), np.zeros(3))
    np.testing.assert_allclose(out.reference.pos, START, atol=1e-12)
    np.testing.assert_allclose(out.reference.vel, 0.0, atol=1e-12)
    # anchored once: a later step elsewhere does not move the start
    later = core.step(0.005, np.array(START) + 1.0, np.zeros(3))
    np.testing.assert_allclose(later.reference.pos, START, atol=1e-3)


def test_the_paper_ellipse_is_not_moved():
    core = core_with(dict(ELLIPSE))
    out = core.step(0.0, np.array(START), np.zeros(3))
    np.testing.assert_allclose(out.reference.pos, [30.0, 0.0, math.pi / 2], atol=1e-12)
    assert type(core.reference.base) is EllipseReference


def test_station_keeping_holds_the_first_pose():
    ref = StationKeepingReference()
    ref.anchor(START)
    ref.anchor((9.0, 9.0, 9.0))
    for t in (0.0, 10.0, 1e4):
        s = ref.sample(t)
        np.testing.assert_array_equal(s.pos, START)
        np.testing.assert_array_equal(s.vel, 0.0)
        np.testing.assert_array_equal(s.acc, 0.0)


def test_ellipse_from_pose_is_the_ellipse_moved_rigidly():
    base = EllipseReference.from_dict(ELLIPSE)
    ref = PoseAnchoredReference(base)
    ref.anchor(START)
    dpsi = START[2] - math.pi / 2
    times = np.linspace(0.0, 130.0, 27)
    for t1, t2 in zip(times[:-1], times[1:]):
        a, b = base.sample(t1).pos, base.sample(t2).pos
        p, q = ref.sample(t1).pos, ref.sample(t2).pos
        assert math.dist(p[:2], q[:2]) == pytest.approx(math.dist(a[:2], b[:2]), abs=1e-9)
        assert p[2] - a[2] == pytest.approx(dpsi, abs=1e-12)
        # the heading stays the direction of the path velocity
        v = ref.sample(t2).vel
        if math.hypot(v[0], v[1]) > 1e-3:
            assert math.atan2(v[1], v[0]) == pytest.approx(
                math.atan2(math.sin(q[2]), math.cos(q[2])), abs=1e-9
            )
    for t in (3.0, 40.0, 90.0):
        np.testing.assert_allclose(central(lambda s: ref.sample(s).pos, t), ref.sample(t).vel,
                                   atol=1e-6)
        np.testing.assert_allclose(central(lambda s: ref.sample(s).vel, t), ref.sample(t).acc,
                                   atol=1e-6)


def test_scale_shrinks_the_ellipse():
    ref = make_reference(dict(ELLIPSE, scale=0.1))
    assert (ref.semi_axis_x, ref.semi_axis_y, ref.period_s) == (3.0, 2.0, 120.0)


def waypoint_reference():
    ref = make_reference(WAYPOINTS)
    assert isinstance(ref, WaypointReference)
    ref.anchor(START)
    return ref


def test_waypoint_legs_turn_then_go_straight_and_stop_at_each_waypoint():
    ref = waypoint_reference()
    turn, leg1, leg2 = ref.segments
    assert turn.start == START and turn.end[:2] == START[:2]
    assert turn.end[2] == pytest.approx(0.0)  # along the leg (+x)
    assert leg1.end == (6.0, -1.0, turn.end[2])
    assert leg2.end[:2] == (6.0, 3.0) and leg2.end[2] == pytest.approx(1.0)
    for seg in ref.segments:  # at rest at each joint
        np.testing.assert_allclose(ref.sample(seg.t0 + seg.duration).vel, 0.0, atol=1e-12)
    mid = ref.sample(leg1.t0 + leg1.duration / 2)
    assert mid.pos[1] == pytest.approx(-1.0) and mid.vel[0] == pytest.approx(0.5)
    end = ref.sample(ref.duration_s + 100.0)
    np.testing.assert_allclose(end.pos, leg2.end)


def test_waypoint_speeds_and_derivatives():
    ref = waypoint_reference()
    times = np.linspace(0.0, ref.duration_s, 2001)
    speed = [math.hypot(*ref.sample(t).vel[:2]) for t in times]
    yaw_rate = [abs(ref.sample(t).vel[2]) for t in times]
    assert max(speed) <= 0.5 + 1e-9 and max(yaw_rate) <= 0.1 + 1e-9
    for t in times[1:-1:97]:
        np.testing.assert_allclose(central(lambda s: ref.sample(s).pos, t), ref.sample(t).vel,
                                   atol=1e-6)
        np.testing.assert_allclose(central(lambda s: ref.sample(s).vel, t), ref.sample(t).acc,
                                   atol=1e-5)


def test_waypoints_flat_rows_mappings_and_file_agree(tmp_path):
    rows = parse_waypoints([[6.0, -1.0, None, 0.5], [6.0, 3.0, 1.0, 0.25]])
    flat = parse_waypoints([6.0, -1.0, math.nan, 0.5, 6.0, 3.0, 1.0, 0.25])
    maps = parse_waypoints([{'x': 6.0, 'y': -1.0, 'speed': 0.5},
                            {'x': 6.0, 'y': 3.0, 'psi': 1.0, 'speed': 0.25}])
    path = tmp_path / 'mission.csv'
    path.write_text('# x m, y m, psi rad, speed m/s\n6.0, -1.0, nan, 0.5\n\n6.0, 3.0, 1.0, 0.25\n')
    from_file = load_waypoints(path)
    for other in (flat, maps, from_file):
        assert [(w.x, w.y, w.speed) for w in other] == [(w.x, w.y, w.speed) for w in rows]
        assert math.isnan(other[0].psi) and other[1].psi == 1.0
    ref = make_reference({'type': 'waypoints', 'waypoints_file': str(path), 'turn_rate': 0.1,
                          'waypoints': [math.nan] * 4})
    assert [(w.x, w.y, w.speed) for w in ref.waypoints] == [(w.x, w.y, w.speed) for w in rows]


@pytest.mark.parametrize(
    'block, message',
    [
        ({'type': 'circle'}, 'reference.type must be one of'),
        ({'type': 'station_keeping', 'radius': 1.0}, "unknown keys ['radius']"),
        (dict(ELLIPSE, scale=0.0), 'reference.scale must be > 0'),
        (dict(ELLIPSE, from_current_pose='yes'), 'from_current_pose must be true or false'),
        ({'type': 'waypoints', 'turn_rate': 0.1}, 'needs waypoints or waypoints_file'),
        ({'type': 'waypoints', 'waypoints': [1.0, 2.0, 3.0], 'turn_rate': 0.1}, '4 numbers'),
        ({'type': 'waypoints', 'waypoints': [[1.0, 2.0, 0.0, 0.0]], 'turn_rate': 0.1},
         'speed must be > 0'),
        ({'type': 'waypoints', 'waypoints': [math.nan] * 4, 'turn_rate': 0.1},
         'waypoints[0] must be a finite number'),
        ({'type': 'waypoints', 'waypoints': [[1.0, 2.0, 0.0, 1.0]], 'turn_rate': -1.0},
         'turn_rate must be > 0'),
        ({'type': 'waypoints', 'waypoints_file': '/nonexistent.csv', 'turn_rate': 0.1},
         "waypoints_file '/nonexistent.csv'"),
    ],
)
def test_bad_reference_blocks(block, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        make_reference(block)


SCENARIO = {
    'name': 'mission',
    'duration_s': 10.0,
    'initial_state': {'x1': list(START), 'x2': [0.0, 0.0, 0.0]},
}


@pytest.mark.parametrize(
    'reference, message',
    [
        ({'type': 'station_keeping', 'center_x': 1.0}, "unknown key 'reference.center_x'"),
        ({'type': 'orbit'}, "'reference.type': expected one of"),
        ({'scale': -2.0}, "'reference.scale': expected a number > 0"),
        ({'from_current_pose': 1}, "'reference.from_current_pose': expected true or false"),
        ({'heading': 'north'}, "'reference.heading'"),
        ({'type': 'waypoints'}, 'exactly one of'),
        ({'type': 'waypoints', 'waypoints': [[1.0, 2.0, None, 0.0]]},
         "'reference.waypoints[0].speed': expected a speed > 0 m/s"),
        ({'type': 'waypoints', 'waypoints': [[1.0, 2.0]]}, "'reference.waypoints[0]'"),
        ({'type': 'waypoints', 'waypoints_file': 'nowhere.csv'}, 'a readable file'),
    ],
)
def test_scenario_reference_schema(reference, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        scenario_from_dict(dict(SCENARIO, reference=reference))


def test_scenario_waypoints_reach_the_controller_as_parameters(tmp_path):
    (tmp_path / 'legs.csv').write_text('6.0, -1.0, , 0.5\n')
    path = tmp_path / 'mission.yaml'
    doc = dict(SCENARIO, reference={'type': 'waypoints', 'waypoints_file': 'legs.csv'})
    path.write_text(yaml.safe_dump(doc))
    sc = load_scenario(path)
    assert sc.reference['waypoints_file'] == str((tmp_path / 'legs.csv').resolve())
    sc = scenario_from_dict(dict(SCENARIO, reference=WAYPOINTS))
    params = controller_parameters(sc)
    flat = params['reference.waypoints']
    assert len(flat) == 8 and math.isnan(flat[2]) and flat[3] == 0.5
    assert ros_argument('reference.waypoints', flat) == (
        'reference.waypoints:=[6.0, -1.0, .nan, 0.5, 6.0, 3.0, 1.0, 0.25]'
    )


def test_pool_station_holds_the_start_pose_through_a_fault():
    """
    Still water: station keeping commands u ~ 0, so w3 = 0.7 changes the force by (1 - w3) u ~ 0.

    Far below c1 = 300 N: the fault is not detectable here (no AFD phase, no false decision);
    the pose is held.
    """
    sc = load_scenario('pool_station')
    s = closed_loop.run(sc, 0, record=True)
    x1, ref = s['trace']['x1'], s['trace']['ref']
    start = np.array(sc.initial_x1)
    np.testing.assert_allclose(ref[0], start, atol=0.01)  # the first (noisy) odometry
    assert np.max(np.hypot(*(x1[:, :2] - start[:2]).T)) < 0.02
    assert np.max(np.abs(x1[:, 2] - start[2])) < 0.01
    assert s['w_true_final'][2] == pytest.approx(0.7)
    assert s['afd_phases'] == [] and s['w_hat_final'] == [1.0, 1.0, 1.0, 1.0]


def test_setpoints_from_a_mission_layer():
    core = core_with({'type': 'topic', 'topic': '/rov/mission/setpoint', 'speed': 0.25,
                      'turn_rate': 0.1})
    with pytest.raises(ValueError, match='before the first step'):
        core.set_target(0.0, (1.0, 1.0, 0.0))
    out = core.step(0.0, np.array(START), np.zeros(3))
    np.testing.assert_allclose(out.reference.pos, START)  # held until a setpoint
    core.set_target(1.0, (3.0, -1.0, 0.5))
    seg = core.reference.base.segments[0]
    assert seg.start == START and seg.t0 == 1.0
    assert seg.duration == pytest.approx(1.875 * max(1.0 / 0.25, 0.2 / 0.1))
    np.testing.assert_allclose(core.step(1.0, np.array(START), np.zeros(3)).reference.vel, 0.0)
    mid = core.step(1.0 + seg.duration / 2, np.array(START), np.zeros(3)).reference
    assert mid.vel[0] == pytest.approx(0.25) and mid.pos[0] == pytest.approx(2.5)
    end = core.step(1.0 + seg.duration + 5.0, np.array(START), np.zeros(3)).reference
    np.testing.assert_allclose(end.pos, (3.0, -1.0, 0.5))
    np.testing.assert_allclose(end.vel, 0.0)
    with pytest.raises(ValueError, match='takes no setpoints'):
        core_with({'type': 'station_keeping'}).set_target(0.0, START)


def test_setpoint_during_a_motion_restarts_from_the_pose_reached():
    ref = make_reference({'type': 'topic', 'topic': '/sp', 'speed': 0.5, 'turn_rate': 0.1})
    ref.anchor(START)
    ref.set_target(0.0, (10.0, -1.0, 0.3))
    here = ref.sample(3.0).pos
    ref.set_target(3.0, (0.0, 0.0, 0.3))
    np.testing.assert_allclose(ref.sample(3.0).pos, here)
    assert ref.target == (0.0, 0.0, 0.3)


def test_scenario_topic_reference():
    sc = scenario_from_dict(dict(SCENARIO, reference={'type': 'topic', 'topic': '/sp',
                                                      'speed': 0.2}))
    assert controller_parameters(sc)['reference.speed'] == 0.2
    with pytest.raises(ScenarioError, match='absolute topic name'):
        scenario_from_dict(dict(SCENARIO, reference={'type': 'topic', 'topic': 'sp'}))


def test_controller_node_takes_setpoints_from_a_topic(context, spin_until, spin_for):
    h = Harness(
        context, spin_until, spin_for, 'mode:=lockstep', 'odom_timeout_s:=30.0',
        'reference.type:=topic', 'reference.topic:=/mission/sp',
    )
    try:
        paths = []
        h.driver.create_subscription(msg.Path, REFERENCE_PATH, paths.append, qos.LATCHED_QOS)
        setpoint = h.driver.create_publisher(msg.PoseStamped, '/mission/sp', qos.COMMAND_QOS)
        assert spin_until(h.ex, lambda: setpoint.get_subscription_count() >= 1, timeout=10.0)
        t = h.now()
        h.send_odom(t, np.array(START), np.zeros(3))
        assert h.wait_thrust(1) and spin_until(h.ex, lambda: len(h.ref) == 1)
        first = h.ref[0].pose.position
        assert (first.x, first.y) == pytest.approx(START[:2])
        # the path is republished from the anchored start
        assert spin_until(h.ex, lambda: paths and paths[-1].poses[0].pose.position.x == START[0])
        sp = msg.PoseStamped()
        sp.header.frame_id = 'world'
        sp.pose.position.x, sp.pose.position.y = 4.0, -1.0
        sp.pose.orientation.z, sp.pose.orientation.w = math.sin(0.15), math.cos(0.15)
        setpoint.publish(sp)
        assert spin_until(h.ex, lambda: h.node.step.setpoints is not None)
        h.send_odom(t + 0.005, np.array(START), np.zeros(3))  # taken after this step
        assert h.wait_thrust(2)
        assert h.node.core.reference.base.target == pytest.approx((4.0, -1.0, 0.3))
        h.send_odom(t + 2.0, np.array(START), np.zeros(3))
        assert h.wait_thrust(3) and spin_until(h.ex, lambda: len(h.ref) == 3)
        assert START[0] < h.ref[2].pose.position.x < 4.0
        # a nav_msgs/Path on reference.path_topic: its poses followed as waypoints
        path_pub = h.driver.create_publisher(msg.Path, '/rov/mission/path', qos.COMMAND_QOS)
        assert spin_until(h.ex, lambda: path_pub.get_subscription_count() >= 1, timeout=10.0)
        path = msg.Path()
        path.header.frame_id = 'world'
        for x, y in ((4.0, 2.0), (0.0, 2.0)):
            pose = msg.PoseStamped()
            pose.pose.position.x, pose.pose.position.y = x, y
            pose.pose.orientation.w = 1.0
            path.poses.append(pose)
        path_pub.publish(path)
        assert spin_until(h.ex, lambda: h.node.step.setpoints is not None)
        h.send_odom(t + 2.005, np.array(START), np.zeros(3))
        assert h.wait_thrust(4)
        segments = h.node.core.reference.base.segments
        assert [seg.end[:2] for seg in segments] == [(4.0, 2.0), (0.0, 2.0)]
    finally:
        h.close()


@pytest.mark.parametrize(
    'block', [WAYPOINTS, dict(ELLIPSE, from_current_pose=True)], ids=['waypoints', 'ellipse']
)
def test_a_controller_restarted_mid_mission_starts_from_its_pose(block):
    core = core_with(block)
    core.set_time_origin(100.0)  # reference_origin_s of a restarted controller
    out = core.step(137.0, np.array(START), np.zeros(3))
    np.testing.assert_allclose(out.reference.pos, START, atol=1e-12)
    np.testing.assert_allclose(out.reference.vel, 0.0, atol=1e-12)
    assert core.reference.base.start_time == 37.0


def test_a_path_is_followed_as_waypoints():
    ref = make_reference({'type': 'topic', 'topic': '/sp', 'speed': 0.5, 'turn_rate': 0.1})
    ref.anchor(START)
    ref.set_path(2.0, [(4.0, -1.0, 0.3), (4.0, 1.0, 0.3)])
    first, second = ref.segments
    assert first.start == START and first.t0 == 2.0
    assert second.t0 == pytest.approx(first.t0 + first.duration)
    np.testing.assert_allclose(ref.sample(second.t0 + second.duration).pos, (4.0, 1.0, 0.3))
    with pytest.raises(ValueError, match='at least one pose'):
        ref.set_path(3.0, [])
