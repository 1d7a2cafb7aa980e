from glob import glob

from setuptools import find_packages, setup

package_name = 'hubo_bringup'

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
        'Starts and supervises the hubo_ws nodes, records bags with rosbags, plots the bags.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'hubo-bringup = hubo_bringup.main:main',
            'bringup = hubo_bringup.main:main',
            'hubo-report = hubo_bringup.report:main',
            'report = hubo_bringup.report:main',
            'recorder_node = hubo_bringup.recorder:main',
        ],
    },
)
