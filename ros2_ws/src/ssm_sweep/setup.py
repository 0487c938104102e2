"""Build description of the ament_python package ssm_sweep."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_sweep'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/sweeps', glob('sweeps/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description='Design-space sweeps of ssm-sim on Dask distributed: sweep specs, one point per headless run (or graph run), the stability criterion, results.csv and stability maps; the scripts/sweep command.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
