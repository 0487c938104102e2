"""Build description of the ament_python package ssm_camera."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_camera'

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
    description='Synthetic 1 kHz 128x128 mono8 camera on the sensor arm: pinhole model and renderer of the taped course.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'camera = ssm_camera.node:main'
        ],
    },
)
