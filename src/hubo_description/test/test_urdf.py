"""The generated URDF: its tree, names, limits and inertias against the model file."""

import math
import os
from pathlib import Path
import subprocess
import sys
from xml.etree import ElementTree

from hubo_description import registry, urdf
from hubo_description.model import load_model
import numpy as np
import pytest

MODEL = load_model()


@pytest.fixture(scope='module')
def robot():
    return ElementTree.fromstring(urdf.robot_urdf(MODEL))


def test_the_tree_has_both_legs_from_base_link_to_the_soles(robot):
    joints = {j.get('name'): j for j in robot.findall('joint')}
    links = {link.get('name') for link in robot.findall('link')}
    children = {j.find('child').get('link') for j in joints.values()}
    assert links - children == {registry.FRAME_BASE_LINK}          # one root
    revolute = [name for name, j in joints.items() if j.get('type') == 'revolute']
    assert revolute == list(MODEL.joint_names)
    for side in registry.LEGS:
        leg = MODEL.leg(side)
        assert leg.sole_frame == {'left': 'l_sole', 'right': 'r_sole'}[side]
        chain, link = [], leg.sole_frame
        while link != registry.FRAME_BASE_LINK:
            joint = next(j for j in joints.values() if j.find('child').get('link') == link)
            chain.append(joint.get('name'))
            link = joint.find('parent').get('link')
        assert chain[::-1] == [urdf.DH_BASE_JOINT, *leg.joint_names, f'{leg.sole_frame}_joint']


def test_limits_and_axes_are_the_model_files(robot):
    joints = {j.get('name'): j for j in robot.findall('joint')}
    for side in registry.LEGS:
        leg = MODEL.leg(side)
        for name, lower, upper in zip(leg.joint_names, leg.lower, leg.upper):
            limit = joints[name].find('limit')
            assert float(limit.get('lower')) == lower and float(limit.get('upper')) == upper
            assert joints[name].find('axis').get('xyz') == '0.0 0.0 1.0'


def test_links_carry_the_model_files_cylinders(robot):
    links = {link.get('name'): link for link in robot.findall('link')}
    for side in registry.LEGS:
        leg = MODEL.leg(side)
        inertia = leg.link_inertia()
        for i, name in enumerate(leg.joint_names):
            link = links[urdf.link_name(name)]
            inertial = link.find('inertial')
            assert float(inertial.find('mass').get('value')) == leg.link_mass[i]
            xyz = [float(v) for v in inertial.find('origin').get('xyz').split()]
            assert xyz == leg.link_com[i].tolist()
            tensor = inertial.find('inertia')
            assert float(tensor.get('ixx')) == inertia[i, 0, 0]
            assert float(tensor.get('iyy')) == inertia[i, 1, 1]
            assert float(tensor.get('izz')) == inertia[i, 2, 2]
            for kind in ('visual', 'collision'):
                cylinder = link.find(f'{kind}/geometry/cylinder')
                assert float(cylinder.get('radius')) == leg.link_radius[i]
                assert float(cylinder.get('length')) == leg.link_length[i]


@pytest.mark.parametrize('rpy', [(0.1, 0.2, 0.3), (0.0, math.pi / 2, 0.4),
                                 (0.7, -math.pi / 2, 0.0), (-3.0, 0.0, 2.0)])
def test_matrix_to_rpy_inverts_urdfs_convention(rpy):
    roll, pitch, yaw = rpy

    def rot(axis, angle):
        c, s = math.cos(angle), math.sin(angle)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        R = np.eye(3)
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        return R
    R = rot(2, yaw) @ rot(1, pitch) @ rot(0, roll)
    r, p, y = urdf.matrix_to_rpy(R)
    np.testing.assert_allclose(rot(2, y) @ rot(1, p) @ rot(0, r), R, atol=1e-15)


def test_the_command_writes_the_urdf_to_stdout():
    # The package this test imports, in the child too (not a stale installed one).
    root = str(Path(urdf.__file__).resolve().parents[1])
    env = {**os.environ, 'PYTHONPATH': os.pathsep.join(
        p for p in (root, os.environ.get('PYTHONPATH', '')) if p)}
    out = subprocess.run([sys.executable, '-m', 'hubo_description.urdf'], check=True,
                         capture_output=True, text=True, env=env).stdout
    assert out == urdf.robot_urdf()
