"""Build description of the ament_python package ssm_recorder."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_recorder'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description="Recorder of ssm-sim: subscribes to the graph's topics and writes them, byte for byte, to an MCAP rosbag2 bag; reports its progress for lockstep back-pressure.",
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = ssm_recorder.node:main'
        ],
    },
)
