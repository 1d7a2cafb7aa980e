from setuptools import find_packages, setup

package_name = 'hubo_dashboard'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='hubo_ws maintainers',
    maintainer_email='maintainer@example.com',
    description='The report GUI as a live web dashboard of the HUBO FX-1 suite.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'dashboard_node = hubo_dashboard.node:main',
        ],
    },
)
