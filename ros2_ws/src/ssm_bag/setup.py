"""Build description of the ament_python package ssm_bag."""

from setuptools import find_packages, setup

PACKAGE = 'ssm_bag'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),

    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description='ROS-free rosbag2 MCAP library of ssm-sim: writer, reader, numpy arrays of the recorded topics, stamp-grid gap check, repair of damaged bags, and the scripts/bag command.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
