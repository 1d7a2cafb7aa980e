"""
The suite's one DDS configuration: a Fast DDS profile that keeps every packet on loopback.

Why not ROS 2's stock ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: under it rmw_fastrtps installs
a shared-memory transport beside UDPv4, and every participant that joins makes each running one
hold its send mutex in the shared-memory port health check, for up to 0.37 s per join
(docs/benchmarks.md, "Participant joins"). So the suite runs on ``config/fastdds_loopback.xml``:
one UDPv4 transport bound to 127.0.0.1, no shared memory, unicast discovery to 127.0.0.1 only.
rmw_fastrtps honours a profile's transports only when the discovery range is ``SYSTEM_DEFAULT``
(under ``LOCALHOST`` it replaces them), so :func:`environment` sets both, together:

=================================  ===========================================================
``FASTRTPS_DEFAULT_PROFILES_FILE``  the profile (installed to ``share/hubo_common/config``)
``ROS_AUTOMATIC_DISCOVERY_RANGE``   ``SYSTEM_DEFAULT`` (the profile decides, and says loopback)
``ROS_STATIC_PEERS``                removed: under SYSTEM_DEFAULT rmw ignores it; peers of a
                                    suite split over machines go into a derived profile
                                    (:func:`write_peers_profile`)
=================================  ===========================================================

Stock clients (``ros2`` CLI, a user's own nodes with ``LOCALHOST`` and no profile) announce
themselves to the same 127.0.0.1 ports and talk to the suite over UDP. ``HUBO_DDS=localhost``
switches a process (and the suite it starts) to the stock LOCALHOST settings instead, e.g. for
comparisons (``bench/join_stall``); a middleware other than rmw_fastrtps_cpp gets them too, since
the profile is Fast DDS's. Pure Python (no rclpy): it only computes environments and files, which
must be in place before ``rclpy.init``.
"""

import hashlib
import os
from pathlib import Path
import socket
import tempfile
import xml.etree.ElementTree as ET

PROFILE_FILE_NAME = 'fastdds_loopback.xml'
PROFILE_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'
RANGE_ENV = 'ROS_AUTOMATIC_DISCOVERY_RANGE'
PEERS_ENV = 'ROS_STATIC_PEERS'
MODE_ENV = 'HUBO_DDS'
MODE_LOOPBACK, MODE_LOCALHOST = 'loopback', 'localhost'
FASTRTPS = 'rmw_fastrtps_cpp'
LOOPBACK = '127.0.0.1'
# Variables that decide how a process discovers others (saved and restored around a test).
VARIABLES = (RANGE_ENV, PEERS_ENV, PROFILE_ENV, 'FASTDDS_DEFAULT_PROFILES_FILE',
             'ROS_LOCALHOST_ONLY', MODE_ENV)
_XMLNS = 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'


def profile_path():
    """
    Path of the suite's loopback profile: the source tree's ``config/`` or the installed share.

    The source tree's file wins when this module runs from it (as for the model file), so tests
    of the source code use the source profile.
    """
    source = Path(__file__).resolve().parents[1] / 'config' / PROFILE_FILE_NAME
    if source.is_file():
        return source
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('hubo_common')) / 'config' / PROFILE_FILE_NAME


def mode(env=None):
    """
    Tell which DDS settings a process with environment ``env`` gets: loopback or localhost.

    >>> mode({}), mode({'HUBO_DDS': 'localhost'}), mode({'RMW_IMPLEMENTATION': 'rmw_zenoh_cpp'})
    ('loopback', 'localhost', 'localhost')
    """
    env = os.environ if env is None else env
    if env.get('RMW_IMPLEMENTATION', FASTRTPS) != FASTRTPS:
        return MODE_LOCALHOST
    value = env.get(MODE_ENV, MODE_LOOPBACK) or MODE_LOOPBACK
    if value not in (MODE_LOOPBACK, MODE_LOCALHOST):
        raise ValueError(f'{MODE_ENV}={value!r}: want {MODE_LOOPBACK!r} or {MODE_LOCALHOST!r}')
    return value


def environment(base=None, static_peers=(), profile_dir=None):
    """
    Return a copy of ``base`` (default ``os.environ``) with the suite's DDS settings.

    ``static_peers``: addresses (or host names) of the other machines of a suite split over
    several; they get a derived profile written to ``profile_dir`` (default the temp dir).
    ``ROS_DOMAIN_ID`` is left as it is.

    >>> env = environment({'ROS_STATIC_PEERS': '10.0.0.9', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'X'})
    >>> env['ROS_AUTOMATIC_DISCOVERY_RANGE'], 'ROS_STATIC_PEERS' in env
    ('SYSTEM_DEFAULT', False)
    >>> Path(env['FASTRTPS_DEFAULT_PROFILES_FILE']).name
    'fastdds_loopback.xml'
    >>> environment({'HUBO_DDS': 'localhost'})['ROS_AUTOMATIC_DISCOVERY_RANGE']
    'LOCALHOST'
    """
    env = dict(os.environ if base is None else base)
    peers = [p for p in static_peers if p]
    for key in (PEERS_ENV, PROFILE_ENV, 'FASTDDS_DEFAULT_PROFILES_FILE', 'ROS_LOCALHOST_ONLY'):
        env.pop(key, None)
    if mode(env) == MODE_LOCALHOST:
        env[RANGE_ENV] = 'LOCALHOST'
        if peers:
            env[PEERS_ENV] = ';'.join(peers)
        return env
    profile = write_peers_profile(peers, profile_dir) if peers else profile_path()
    env[PROFILE_ENV] = str(profile)
    env[RANGE_ENV] = 'SYSTEM_DEFAULT'
    return env


def apply(static_peers=()):
    """Put :func:`environment` into ``os.environ`` (before ``rclpy.init``); return it."""
    env = environment(static_peers=static_peers)
    for key in VARIABLES:
        if key not in env:
            os.environ.pop(key, None)
    os.environ.update(env)
    return env


def local_address_towards(peer):
    """
    Return the IPv4 address of this machine that packets to ``peer`` leave from.

    A connected UDP socket makes the kernel choose the route; nothing is sent.

    >>> local_address_towards('127.0.0.1')
    '127.0.0.1'
    """
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.connect((socket.gethostbyname(peer), 9))
        return sock.getsockname()[0]


def peers_profile_text(peers, local_addresses):
    """
    Return the loopback profile's XML with ``peers`` and the ``local_addresses`` added.

    The transport may use the local addresses (the ones facing the peers) beside 127.0.0.1,
    discovery listens on them too, and announces itself to every peer as well as to 127.0.0.1.

    >>> text = peers_profile_text(['10.0.0.2'], ['10.0.0.1'])
    >>> text.count('10.0.0.1'), text.count('10.0.0.2'), text.count('127.0.0.1')
    (2, 1, 3)
    """
    ET.register_namespace('', _XMLNS)
    root = ET.parse(profile_path()).getroot()
    ns = {'d': _XMLNS}
    locals_ = [a for a in dict.fromkeys(local_addresses) if a != LOOPBACK]
    for whitelist in root.iterfind('.//d:interfaceWhiteList', ns):
        for address in locals_:
            ET.SubElement(whitelist, f'{{{_XMLNS}}}address').text = address
    for tag, addresses in (('metatrafficUnicastLocatorList', locals_),
                           ('initialPeersList', peers)):
        for locator_list in root.iterfind(f'.//d:{tag}', ns):
            for address in addresses:
                udp = ET.SubElement(ET.SubElement(locator_list, f'{{{_XMLNS}}}locator'),
                                    f'{{{_XMLNS}}}udpv4')
                ET.SubElement(udp, f'{{{_XMLNS}}}address').text = address
    ET.indent(root)
    return ET.tostring(root, encoding='unicode', xml_declaration=True) + '\n'


def write_peers_profile(peers, directory=None):
    """
    Write the profile for a suite split over machines (peers ``peers``); return its path.

    Peer names are resolved to IPv4 addresses here, as rmw does with ``ROS_STATIC_PEERS``. The
    file name depends on the content only, so every process of one suite shares one file.
    """
    addresses = [socket.gethostbyname(p) for p in peers]
    text = peers_profile_text(addresses, [local_address_towards(a) for a in addresses])
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    path = Path(directory or tempfile.gettempdir()) / f'hubo_dds_peers_{digest}.xml'
    if not path.is_file() or path.read_text() != text:
        partial = path.with_suffix(f'.{os.getpid()}.tmp')
        partial.write_text(text)
        partial.replace(path)
    return path


def shell_lines(env_before, env_after):
    """
    POSIX shell lines that turn ``env_before`` into ``env_after`` for :data:`VARIABLES`.

    >>> shell_lines({'ROS_STATIC_PEERS': 'a'}, {'HUBO_DDS': 'localhost'})
    ['unset ROS_STATIC_PEERS', 'export HUBO_DDS=localhost']
    """
    import shlex
    lines = []
    for key in VARIABLES:
        if key in env_after:
            if env_before.get(key) != env_after[key]:
                lines.append(f'export {key}={shlex.quote(env_after[key])}')
        elif key in env_before:
            lines.append(f'unset {key}')
    return lines


def main(argv=None):
    """
    Print the shell commands that give a shell the suite's DDS settings.

    ``eval "$(python3 -m hubo_common.dds)"`` (scripts/env.sh does it): afterwards every ROS 2
    program started from that shell runs on the suite's loopback profile.
    """
    import argparse
    p = argparse.ArgumentParser(prog='python -m hubo_common.dds', description=main.__doc__)
    p.add_argument('--static-peers', default='', metavar='ADDR[,ADDR]',
                   help='other machines of a suite split over several (docs/distributed.md)')
    args = p.parse_args(argv)
    peers = [a.strip() for a in args.static_peers.split(',') if a.strip()]
    print('\n'.join(shell_lines(os.environ, environment(static_peers=peers))))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
