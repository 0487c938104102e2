"""Build description of the ament_python package ssm_tools."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ssm_tools'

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
    description='Tools of ssm-sim: MCAP recorder node, bag library and repair, analysis and figures, launcher, topic tool, headless core loop, benchmark.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = ssm_tools.recorder_node:main'
        ],
    },
)
