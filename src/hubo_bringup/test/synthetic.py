"""A synthetic bag of the suite's topics, written with rosbags (for the bag and report tests)."""

from hubo_bringup.bag import BagWriter, make_typestore, qos
from hubo_description import registry
import numpy as np

RATE_HZ = 100.0
T0_S = 1_700_000_000


def names():
    """Return the suite's 12 joint names."""
    from hubo_description.model import load_model
    return list(load_model().joint_names)


def _header(store, t, frame=''):
    """Header stamped T0_S + t [s] (t relative, so that the nanoseconds stay exact)."""
    sec = int(np.floor(t))
    Header, Time = store.types['std_msgs/msg/Header'], store.types['builtin_interfaces/msg/Time']
    return Header(Time(T0_S + sec, int(round((t - sec) * 1e9))), frame)


def joint_state(store, t, joint_names, position=(), velocity=(), effort=()):
    """Build a sensor_msgs/JointState message object."""
    JointState = store.types['sensor_msgs/msg/JointState']
    return JointState(_header(store, t), list(joint_names), np.asarray(position, float),
                      np.asarray(velocity, float), np.asarray(effort, float))


def plan(store, t, joint_names, times, positions, velocities, motion):
    """Build a JointTrajectory message whose header.frame_id names the motion."""
    Traj = store.types['trajectory_msgs/msg/JointTrajectory']
    Point = store.types['trajectory_msgs/msg/JointTrajectoryPoint']
    Duration = store.types['builtin_interfaces/msg/Duration']
    points = []
    for tk, p, v in zip(times, positions, velocities):
        sec = int(np.floor(tk))
        points.append(Point(np.asarray(p, float), np.asarray(v, float), np.zeros(len(p)),
                            np.array([]), Duration(sec, int(round((tk - sec) * 1e9)))))
    return Traj(_header(store, t, motion), list(joint_names), points)


def balance(store, t, k, n):
    """Build the hubo_interfaces/Balance of sample ``k`` of ``n`` (the ZMP sways side to side)."""
    T = store.types
    Point, Vector3 = T['geometry_msgs/msg/Point'], T['geometry_msgs/msg/Vector3']
    Wrench = T['geometry_msgs/msg/Wrench']
    y = 0.1 * np.sin(2.0 * np.pi * k / n)
    ground = -1.2
    return T['hubo_interfaces/msg/Balance'](
        header=_header(store, t, registry.FRAME_BASE_LINK), com=Point(0.0, y, 0.1),
        contact_wrench=Wrench(Vector3(0.0, 0.0, 2450.0), Vector3(0.0, 0.0, 0.0)),
        zmp=Point(0.0, y, ground), ground_height=ground, zmp_margin=0.1 - abs(y) / 2,
        left_contact=bool(y > -0.05), right_contact=bool(y < 0.05),
        left_sole=Point(0.0, 0.125, ground), right_sole=Point(0.0, -0.125, ground),
        support_polygon=[Point(x, yy, ground) for x, yy in
                         ((-0.175, -0.24), (0.175, -0.24), (0.175, 0.24), (-0.175, 0.24))],
        base_velocity=Vector3(0.0, 0.0, 0.0), base_acceleration=Vector3(0.0, 0.0, 0.0))


def balance_plan(store, t, times):
    """Build a hubo_interfaces/BalancePlan of the plan ``times`` [s] (the pelvis walks 0.2 m/s)."""
    T = store.types
    Duration, Point = T['builtin_interfaces/msg/Duration'], T['geometry_msgs/msg/Point']
    samples = [balance(store, t, k, len(times)) for k in range(len(times))]
    margins = [b.zmp_margin for b in samples]
    k_min = int(np.argmin(margins))
    return T['hubo_interfaces/msg/BalancePlan'](
        header=_header(store, t, registry.FRAME_BASE_LINK),
        time_from_start=[Duration(int(tk), int(round((tk - int(tk)) * 1e9))) for tk in times],
        samples=samples, base_position=[Point(0.2 * tk, 0.0, 1.2) for tk in times],
        min_zmp_margin=margins[k_min], min_zmp_margin_time=float(times[k_min]))


def q_of(t):
    """Joint angles (N, 12) [rad] of the synthetic walk: smooth, inside every limit."""
    t = np.atleast_1d(t)
    q = np.zeros((len(t), 12))
    q[:, 2] = q[:, 8] = -0.3 * np.sin(np.pi * t / 2.0) ** 2      # hip pitch
    q[:, 3] = q[:, 9] = 0.6 * np.sin(np.pi * t / 2.0) ** 2       # knee
    q[:, 4] = q[:, 10] = -0.3 * np.sin(np.pi * t / 2.0) ** 2     # ankle pitch
    return q


def write_bag(path, duration=4.0, store=None, events=False):
    """Write ``duration`` [s] of every suite topic; return the number of messages per topic."""
    store = store or make_typestore(['hubo_interfaces/msg/BalancePlan'])
    jn = names()
    counts = {}
    latched = qos(transient_local=True, depth=1)
    with BagWriter(path, store) as bag:
        def put(topic, msgtype, msg, t, offered=()):
            stamp_ns = T0_S * 10**9 + int(round(t * 1e9))
            bag.write(topic, msgtype, store.serialize_cdr(msg, msgtype), stamp_ns, offered)
            counts[topic] = counts.get(topic, 0) + 1
        if events:
            String = store.types['std_msgs/msg/String']
            put(registry.BRINGUP_MOTION, 'std_msgs/msg/String', String('walk'), 0.0)
            put(registry.BRINGUP_MOTION, 'std_msgs/msg/String', String('stand'), duration / 2)
        times = np.arange(0.0, 6.0 + 1e-9, 0.5)
        q = q_of(times)
        v = np.zeros_like(q)
        v[1:-1:2] = 0.1                     # zero velocity at t = 0, 1, 2, ... (pose boundaries)
        put(registry.TRAJECTORY, 'trajectory_msgs/msg/JointTrajectory',
            plan(store, 0.0, jn, times, q, v, 'walk'), 0.0, [latched])
        put(registry.BALANCE_PLAN, 'hubo_interfaces/msg/BalancePlan',
            balance_plan(store, 0.0, times), 0.0, [latched])
        put(registry.TRAJECTORY, 'trajectory_msgs/msg/JointTrajectory',
            plan(store, duration / 2, jn, times[:3], q[:3], v[:3], 'stand'),
            duration / 2)
        for k in range(int(duration * RATE_HZ)):
            t = k / RATE_HZ
            qk = q_of(t)[0]
            put(registry.JOINT_STATES, 'sensor_msgs/msg/JointState',
                joint_state(store, t, jn, qk, np.zeros(12)), t, [qos(depth=1000)])
            put(registry.JOINT_TORQUES, 'sensor_msgs/msg/JointState',
                joint_state(store, t, jn, qk, np.zeros(12), 10.0 * qk), t)
            put(registry.LOADED_TORQUES, 'sensor_msgs/msg/JointState',
                joint_state(store, t, jn, qk, np.zeros(12), 20.0 * qk), t)
            put(registry.BALANCE, 'hubo_interfaces/msg/Balance',
                balance(store, t, k, int(duration * RATE_HZ)), t)
            hip = ['l_hip_roll', 'l_hip_pitch']
            decay = np.exp(-5.0 * t) * 0.01
            put(registry.VIBRATION_STATE, 'sensor_msgs/msg/JointState',
                joint_state(store, t, hip, [decay, qk[2] + decay], [0.0, 0.0]), t)
            put(registry.VIBRATION_OPEN_LOOP, 'sensor_msgs/msg/JointState',
                joint_state(store, t, hip, [0.01 * np.cos(20 * t), qk[2] + 0.01 * np.cos(20 * t)],
                            [0, 0]), t)
    return counts
