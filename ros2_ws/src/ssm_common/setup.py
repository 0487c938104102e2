"""Build description of the ament_python package ssm_common."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_common'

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
    description='Shared ROS glue for ssm-sim: parameters declared from typed dataclasses, named-scalar messages, stamps, QoS profiles. Depends on nothing simulated.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            
        ],
    },
)
