from glob import glob

from setuptools import find_packages, setup

package_name = 'hubo_description'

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
    description='The HUBO FX-1 model, frames and names (pure Python).',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    tests_require=['pytest'],
)
