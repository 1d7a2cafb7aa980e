"""The environment hubo-bringup gives its children keeps DDS discovery unicast and local."""

from hubo_bringup.suite import child_environment


def test_children_discover_on_localhost_only_by_default():
    env = child_environment(domain_id=7, base={'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                                               'ROS_STATIC_PEERS': '192.0.2.1'})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert 'ROS_STATIC_PEERS' not in env
    assert env['ROS_DOMAIN_ID'] == '7'


def test_static_peers_are_the_only_way_out():
    env = child_environment(base={}, static_peers=['10.0.0.2', '10.0.0.3'])
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['ROS_STATIC_PEERS'] == '10.0.0.2;10.0.0.3'
