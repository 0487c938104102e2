"""Build description of the ament_python package ssm_mocap."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_mocap'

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
    description='Qualisys ProReflex emulation: 240 Hz positions of the front and rear axle markers with measuring noise and occlusion.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'mocap = ssm_mocap.node:main'
        ],
    },
)
