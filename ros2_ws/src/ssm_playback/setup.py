"""Build description of the ament_python package ssm_playback."""
from setuptools import find_packages, setup

PACKAGE = 'ssm_playback'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['*.xml']},  # the lockstep player's Fast DDS profile
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description='Bags back onto the graph: scripts/bag play (like ros2 bag play, with a lockstep mode) and scripts/replay (the controller open loop on recorded frames).',
    license='Apache-2.0',
    entry_points={'console_scripts': []},
)
