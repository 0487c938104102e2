"""Build description of the ament_python package ssm_view."""
from setuptools import find_packages, setup

PACKAGE = 'ssm_view'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', ['config/view.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description='Watching ssm-sim in Foxglove: the live view node (foxglove-sdk WebSocket server) and the layout foxglove/ssm.json.',
    license='Apache-2.0',
    entry_points={'console_scripts': ['view = ssm_view.node:main']},
)
