"""Build description of the ament_python package ssm_tools."""
from setuptools import find_packages, setup

PACKAGE = 'ssm_tools'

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
    description='ros2cli stand-ins of ssm-sim for machines without ros2cli: scripts/topic (list, echo, hz, info) and scripts/param (list, get, set, describe, dump).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            
        ],
    },
)
