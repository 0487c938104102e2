"""Build description of the ament_python package ssm_vehicle_sim."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_vehicle_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['courses/*.yaml', 'courses/*.csv']},  # the bundled course files
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description='Plant of the rear-wheel-steering SSM vehicle: dynamics, tyres, variable kinetic friction, DC motor, servos, oval course, and the node that owns simulated time (/clock).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'vehicle_sim = ssm_vehicle_sim.node:main'
        ],
    },
)
