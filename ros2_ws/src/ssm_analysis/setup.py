"""Build description of the ament_python package ssm_analysis."""

from setuptools import find_packages, setup

PACKAGE = 'ssm_analysis'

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
    description="Analysis of ssm-sim bags: per-lap metrics, drift episodes, the paper's figures (Fig. 4, Figs. 8/9), comparison of runs; the scripts/analyze and scripts/compare commands.",
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
