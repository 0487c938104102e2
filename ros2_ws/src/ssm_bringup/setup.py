"""Build description of the ament_python package ssm_bringup."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE + '/config/scenarios', glob('config/scenarios/*.yaml')),
        ('share/' + PACKAGE + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description='Bring-up of ssm-sim: the node graph (config/graph.yaml), the scenarios, the launch file, the launcher of ./scripts/run with process supervision, the composed and headless runs, and the README table generator.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
