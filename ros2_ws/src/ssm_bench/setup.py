"""Build description of the ament_python package ssm_bench."""

from setuptools import find_packages, setup

PACKAGE = 'ssm_bench'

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
    description='Benchmarks of ssm-sim (scripts/bench): the whole graph, its parts, the DDS floor, the renderer and the detector. Not a product package: nothing imports it.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)
