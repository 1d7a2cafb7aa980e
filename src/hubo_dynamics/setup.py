from glob import glob

from setuptools import find_packages, setup

package_name = 'hubo_dynamics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hubo_ws maintainers',
    maintainer_email='maintainer@example.com',
    description=(
        'Recursive Newton-Euler joint torques of the HUBO FX-1 legs along the trajectory.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'dynamics_node = hubo_dynamics.node:main',
            'balance_node = hubo_dynamics.balance_node:main',
        ],
    },
)
