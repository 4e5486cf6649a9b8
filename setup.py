# Copyright 2026 compass_walker maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Packaging of compass_walker for plain pip (no ROS) and for colcon (ament_python).

One setup.py serves two layouts:

* plain ``pip install .`` / ``pip install -e .`` (wheel or PEP 660 editable build):
  the console script ``compass-walker`` goes where pip puts scripts (the
  environment's ``bin/``, on PATH).  rclpy is never needed.
* ``colcon build`` (ament_python): colcon runs ``setup.py install`` (or
  ``develop`` for ``--symlink-install``), not a wheel build, with the
  environment variable ``COLCON`` set (colcon-core sets ``os.environ['COLCON'] = '1'`` for every
  subprocess since 2020).  Only then the scripts go to
  ``<install>/lib/compass_walker/`` (where ``ros2 run`` looks) and the ROS
  node executables (simulator, controller, analyzer, walker, recorder) are
  added.

The usual ament template puts ``script_dir``/``install_scripts`` in setup.cfg
instead; that breaks ``pip install -e .`` on setuptools < 64 (Ubuntu 22.04) and
any direct ``setup.py install``/``develop`` outside colcon (scripts land in
``<prefix>/lib/compass_walker``, off PATH), so it is done here conditionally.
``COMPASS_WALKER_ROS_LAYOUT=1`` (or ``0``) forces the ROS (or plain) layout.

The message definitions in ``msg_defs/msg`` (the ``compass_walker_msgs``
interface package) are mapped, not copied, into the package data directory
``compass_walker/msg/`` so that a pip-installed compass_walker can read them
(see ``compass_walker.interfaces``); ``config/*.yaml`` likewise becomes
``compass_walker/_presets/`` (a name unlikely to collide with a module).
"""

import glob
import os
import sys

from setuptools import find_packages, setup
from setuptools.command.develop import develop as _develop
from setuptools.command.install import install as _install

package_name = 'compass_walker'

# Where `ros2 run <package> <executable>` looks: <prefix>/lib/<package>/.
ROS_SCRIPT_DIR = '$base/lib/' + package_name

ROS_EXECUTABLES = [
    'simulator = compass_walker.ros.simulator_node:main',
    'controller = compass_walker.ros.controller_node:main',
    'analyzer = compass_walker.ros.analyzer_node:main',
    'walker = compass_walker.ros.walker:main',
    'recorder = compass_walker.ros.recorder_node:main',
]


# Commands of a PEP 517/660 build (pip): never the ROS layout, even when pip
# itself runs under colcon (e.g. a test that pip-installs the package).
WHEEL_COMMANDS = {'bdist_wheel', 'dist_info', 'editable_wheel'}


def ros_layout():
    """Return True when building for a ROS install space (colcon)."""
    forced = os.environ.get('COMPASS_WALKER_ROS_LAYOUT', '').strip().lower()
    if forced:
        return forced not in ('0', 'false', 'no', 'off')
    if WHEEL_COMMANDS.intersection(sys.argv[1:]):
        return False
    return os.environ.get('COLCON', '') not in ('', '0')


class install(_install):
    """`setup.py install` that puts scripts in lib/<package> under colcon."""

    def finalize_options(self):
        # An explicit --install-scripts (or bdist_wheel's own setting) wins.
        if self.install_scripts is None and ros_layout():
            self.install_scripts = ROS_SCRIPT_DIR
        super().finalize_options()


class develop(_develop):
    """`setup.py develop` (colcon --symlink-install) with the same rule."""

    def finalize_options(self):
        if getattr(self, 'script_dir', None) is None and ros_layout():
            self.script_dir = ROS_SCRIPT_DIR
        super().finalize_options()


console_scripts = ['compass-walker = compass_walker.cli:main']
if ros_layout():
    console_scripts += ROS_EXECUTABLES

# Data directories mapped into the package (no copies in git).  They are
# absent where `colcon build --symlink-install` runs `setup.py develop` (a build
# directory holding symlinks to setup.py and the top-level package only): there
# compass_walker.interfaces reads them from the source tree instead.
DATA_PACKAGES = {
    package_name + '.msg': ('msg_defs/msg', ['*.msg']),
    package_name + '._presets': ('config', ['*.yaml']),
}
DATA_PACKAGES = {k: v for k, v in DATA_PACKAGES.items() if os.path.isdir(v[0])}

packages = find_packages(include=[package_name, package_name + '.*'])
packages += sorted(DATA_PACKAGES)

extras = {
    'bags': ['rosbags>=0.10.11'],
    'plots': ['matplotlib'],
}
# sympy derives the equations of motion independently in test_models.py; hypothesis explores input
test_requires = ['pytest', 'hypothesis', 'sympy'] + extras['bags'] + extras['plots']
extras['test'] = test_requires
extras['all'] = sorted({req for reqs in extras.values() for req in reqs})

setup(
    name=package_name,
    version='0.1.0',
    description=(
        'Planar compass-gait biped walkers with virtual passive dynamic '
        'walking control: Python library, CLI and ROS 2 nodes'),
    long_description=__doc__,
    long_description_content_type='text/plain',
    author='compass_walker maintainers',
    author_email='compass-walker@example.org',
    maintainer='compass_walker maintainers',
    maintainer_email='compass-walker@example.org',
    license='Apache-2.0',
    python_requires='>=3.10',
    packages=packages,
    package_dir={name: path for name, (path, _) in DATA_PACKAGES.items()},
    package_data={name: patterns for name, (_, patterns) in DATA_PACKAGES.items()},
    data_files=[
        ('share/ament_index/resource_index/packages',
         ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', sorted(glob.glob('launch/*.py'))),
        ('share/' + package_name + '/config', sorted(glob.glob('config/*.yaml'))),
    ],
    install_requires=[
        'numpy>=1.21',
        'scipy>=1.8',
        'PyYAML',
    ],
    extras_require=extras,
    tests_require=test_requires,
    zip_safe=False,
    cmdclass={'install': install, 'develop': develop},
    entry_points={'console_scripts': console_scripts},
    classifiers=[
        'License :: OSI Approved :: Apache Software License',
        'Programming Language :: Python :: 3',
        'Topic :: Scientific/Engineering :: Physics',
    ],
)
