"""flexarm: ament_python package (also pip-installable)."""
from glob import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'flexarm'


def config_files():
    """data_files entries installing config/ under share/flexarm/config."""
    entries = []
    for root, _dirs, files in os.walk('config'):
        if files:
            entries.append((os.path.join('share', PACKAGE, root),
                            [os.path.join(root, f) for f in files]))
    return entries


NODES = {
    'plant_sim': 'flexarm_nodes.nodes.plant_sim:main',
    'velocity_controller': 'flexarm_nodes.nodes.velocity_controller:main',
    'vibration_damping': 'flexarm_nodes.nodes.vibration_damping:main',
    'estimator': 'flexarm_nodes.nodes.estimator:main',
    'mpc_planner': 'flexarm_nodes.nodes.mpc_planner:main',
    'recorder': 'flexarm_nodes.nodes.recorder:main',
    'player': 'flexarm_nodes.nodes.player:main',
    'foxglove_relay': 'flexarm_nodes.nodes.foxglove_relay:main',
    'inner_cascade': 'flexarm_nodes.nodes.inner_cascade:main',
}

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=['flexarm_msgs_py', 'flexarm_msgs_py.*',
                                    'flexarm_nodes', 'flexarm_nodes.*',
                                    'flexarm_studies', 'flexarm_studies.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ] + config_files(),
    package_data={'flexarm_nodes': ['py.typed']},
    install_requires=['setuptools'],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='flexarm developers',
    maintainer_email='dev@flexarm.invalid',
    description='Flexible-arm motion without ringing: ROS 2 nodes and a ROS-free core.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [f'{name} = {target}' for name, target in NODES.items()]
        + ['flexarm = flexarm_nodes.cli.main:main'],
    },
)
