"""The environment hubo-bringup gives its children keeps DDS on loopback (unicast, no SHM)."""

import xml.etree.ElementTree as ET

from hubo_bringup.suite import child_environment
from hubo_common import dds

NS = {'d': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}


def _addresses(profile, tag):
    root = ET.parse(profile).getroot()
    return [a.text for a in root.iterfind(f'.//d:{tag}//d:address', NS)]


def test_children_run_on_the_loopback_profile_by_default():
    env = child_environment(domain_id=7, base={'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                                               'ROS_STATIC_PEERS': '192.0.2.1',
                                               'ROS_LOCALHOST_ONLY': '0'})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(dds.profile_path())
    assert 'ROS_STATIC_PEERS' not in env and 'ROS_LOCALHOST_ONLY' not in env
    assert env['ROS_DOMAIN_ID'] == '7'
    profile = env['FASTRTPS_DEFAULT_PROFILES_FILE']
    for tag in ('interfaceWhiteList', 'metatrafficUnicastLocatorList', 'initialPeersList'):
        assert _addresses(profile, tag) == ['127.0.0.1'], tag
    root = ET.parse(profile).getroot()
    assert root.find('.//d:useBuiltinTransports', NS).text == 'false'   # no shared memory
    assert root.find('.//d:transport_descriptor/d:type', NS).text == 'UDPv4'


def test_stock_localhost_on_request():
    env = child_environment(base={'HUBO_DDS': 'localhost', 'ROS_STATIC_PEERS': '192.0.2.1',
                                  'FASTRTPS_DEFAULT_PROFILES_FILE': '/x.xml'})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert 'ROS_STATIC_PEERS' not in env and 'FASTRTPS_DEFAULT_PROFILES_FILE' not in env
    env = child_environment(base={'HUBO_DDS': 'localhost'}, static_peers=['10.0.0.2'])
    assert env['ROS_STATIC_PEERS'] == '10.0.0.2'


def test_static_peers_go_into_a_derived_profile(tmp_path):
    env = child_environment(base={}, static_peers=['127.0.0.2', '127.0.0.3'])
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
    assert 'ROS_STATIC_PEERS' not in env      # rmw ignores it under SYSTEM_DEFAULT
    profile = env['FASTRTPS_DEFAULT_PROFILES_FILE']
    assert profile != str(dds.profile_path())
    assert _addresses(profile, 'initialPeersList') == ['127.0.0.1', '127.0.0.2', '127.0.0.3']
    # Packets to 127.0.0.x leave from 127.0.0.1: no other interface is opened.
    assert _addresses(profile, 'interfaceWhiteList') == ['127.0.0.1']
    # The same peers give the same file (one per suite, whatever the number of processes).
    again = child_environment(base={}, static_peers=['127.0.0.2', '127.0.0.3'])
    assert again['FASTRTPS_DEFAULT_PROFILES_FILE'] == profile


def test_a_peer_behind_another_interface_opens_that_interface_only(tmp_path):
    text = dds.peers_profile_text(['10.0.0.2'], ['10.0.0.1'])
    path = tmp_path / 'p.xml'
    path.write_text(text)
    assert _addresses(path, 'interfaceWhiteList') == ['127.0.0.1', '10.0.0.1']
    assert _addresses(path, 'metatrafficUnicastLocatorList') == ['127.0.0.1', '10.0.0.1']
    assert _addresses(path, 'initialPeersList') == ['127.0.0.1', '10.0.0.2']
