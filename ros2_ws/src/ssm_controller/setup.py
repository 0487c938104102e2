"""Build description of the ament_python package ssm_controller."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_controller'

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
    description='SSM controller: tape detection in camera frames, arm servo loop, rear steering = ratio x measured arm angle. Depends on nothing simulated.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller = ssm_controller.node:main'
        ],
    },
)
