from glob import glob
import os
import sys

from setuptools import find_packages, setup

package_name = 'hubo_description'
here = os.path.dirname(os.path.abspath(__file__))


def generated_urdf():
    """Write the URDF from the model file (hubo_description.urdf) for installation."""
    sys.path.insert(0, here)
    from hubo_description.urdf import robot_urdf, URDF_FILE_NAME
    from hubo_description.model import load_model, MODEL_FILE_NAME
    sys.path.pop(0)
    path = os.path.join(here, 'urdf', URDF_FILE_NAME)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    text = robot_urdf(load_model(os.path.join(here, 'config', MODEL_FILE_NAME)))
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(text)
    return os.path.relpath(path)


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
        ('share/' + package_name + '/urdf', [generated_urdf()]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hubo_ws maintainers',
    maintainer_email='maintainer@example.com',
    description='The HUBO FX-1 model, frames, names and URDF (pure Python).',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'hubo_urdf = hubo_description.urdf:main',
        ],
    },
)
