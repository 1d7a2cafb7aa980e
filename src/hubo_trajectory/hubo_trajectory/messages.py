"""The ROS message of a plan: its tabulated sample as a trajectory_msgs/JointTrajectory."""

from builtin_interfaces.msg import Duration as DurationMsg
from hubo_common.ros import seconds_to_duration
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint


def plan_message(plan, stamp, sample):
    """
    Build the JointTrajectory of ``sample`` (PlanSample of ``plan``) stamped ``stamp`` (Time).

    One point per sample time, ``time_from_start`` counted from the sample's first time; the
    positions [rad], velocities [rad/s] and accelerations [rad/s^2] in the plan's joint order.
    """
    msg = JointTrajectory(joint_names=list(plan.joint_names))
    msg.header.stamp = stamp
    t0 = sample.t[0]
    msg.points = [JointTrajectoryPoint(
        positions=q.tolist(), velocities=qd.tolist(), accelerations=qdd.tolist(),
        time_from_start=seconds_to_duration(t - t0, DurationMsg))
        for t, q, qd, qdd in zip(sample.t, sample.q, sample.qd, sample.qdd)]
    return msg
