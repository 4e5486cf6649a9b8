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
Harness for tests against a real ROS 2 (the colcon install space of this repo).

* Every test here is skipped when ``rclpy`` (or the colcon install space of
  compass_walker) is not available, unless ``COMPASS_REQUIRE_ROS=1``: then each
  of them fails with the reason.  Get the environment with
  ``bash tools/ros_dev_env.sh && . .venv-ros-jazzy/ros_env.sh`` (see docs/ros.md), or
  a sourced ROS 2 workspace (``colcon test`` does that).
* The session gets its own ``ROS_DOMAIN_ID`` (locked in /tmp, so concurrent
  sessions on one machine do not see each other) and discovery is limited to
  localhost.  It is set before anything initialises rclpy, and every process
  started here inherits it.
* ``start_node(name, ...)`` starts ``<prefix>/lib/compass_walker/<name>``: the
  console entry point that ``ros2 run compass_walker <name>`` starts, in its own
  process, with its output captured to a log file; teardown stops it with
  SIGINT (then SIGTERM/SIGKILL if it hangs).
* ``ros_node`` is an rclpy node of the test process on a private context, with
  ``spin_until(...)``; ``param_client(node_name)`` wraps
  ``rclpy.parameter_client.AsyncParameterClient``, the parameter services that
  ``ros2 param get/set`` call.
"""

import os
import pathlib
import re
import sys

import pytest

try:  # a unique module name, importable whatever the pytest import mode
    import ros_harness
except ImportError:
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import ros_harness

DOMAIN_ID = ros_harness.DOMAIN_ID
PACKAGE = ros_harness.PACKAGE
MSG_PACKAGE = ros_harness.MSG_PACKAGE

REQUIRE_ROS = os.environ.get('COMPASS_REQUIRE_ROS', '') == '1'


def pytest_configure(config):
    # rosidl's parser (lark-parser 0.12) imports the deprecated sre_* modules.
    config.addinivalue_line('filterwarnings', 'ignore::DeprecationWarning:lark')


# ---------------------------------------------------------------------------
# Availability of ROS and of the install space.
# ---------------------------------------------------------------------------
try:
    import rclpy  # noqa: F401
    ROS_ERROR = None
except ImportError as exc:  # not installed, or a shared library not found
    ROS_ERROR = f'rclpy is not importable ({type(exc).__name__}: {exc})'


def _find_prefix():
    """Return the install prefix of compass_walker (…/install/compass_walker) or None."""
    try:
        from ament_index_python.packages import get_package_prefix
        return pathlib.Path(get_package_prefix(PACKAGE))
    except (ImportError, LookupError):  # PackageNotFoundError is a KeyError
        install = os.environ.get('COMPASS_ROS_INSTALL')
    if install and (pathlib.Path(install) / PACKAGE).is_dir():
        return pathlib.Path(install) / PACKAGE
    return None


PREFIX = None if ROS_ERROR else _find_prefix()
if ROS_ERROR is None and PREFIX is None:
    ROS_ERROR = ('rclpy imports, but the colcon install space of compass_walker is not on '
                 'AMENT_PREFIX_PATH (build it: bash tools/ros_dev_env.sh)')
HINT = ('; source the ROS environment first: bash tools/ros_dev_env.sh && '
        '. "${COMPASS_ROS_VENV:-.venv-ros-jazzy}/ros_env.sh" '
        '(--distro kilted: .venv-ros-kilted)')


@pytest.fixture(scope='session', autouse=True)
def _ros_required():
    """Skip (or, with COMPASS_REQUIRE_ROS=1, fail) every test here without ROS."""
    if ROS_ERROR is not None:
        if REQUIRE_ROS:
            pytest.fail(f'COMPASS_REQUIRE_ROS=1 but {ROS_ERROR}{HINT}', pytrace=False)
        pytest.skip(f'no ROS 2 environment: {ROS_ERROR}{HINT}')


@pytest.fixture(scope='session')
def install_prefix():
    """Return the install prefix of compass_walker, e.g. ``<ws>/install/compass_walker``."""
    return PREFIX


@pytest.fixture(scope='session')
def msg_install_prefix():
    """Return the install prefix of compass_walker_msgs."""
    from ament_index_python.packages import get_package_prefix
    return pathlib.Path(get_package_prefix(MSG_PACKAGE))


@pytest.fixture(scope='session')
def ros_domain_id():
    """Return the ROS_DOMAIN_ID of this test session."""
    return DOMAIN_ID


@pytest.fixture
def start_process(tmp_path, request):
    """
    Start ``cmd`` as a harness process; stopped with SIGINT at teardown.

    ``start_process(name, cmd, env=None)`` returns a :class:`RosProcess`.
    """
    started = []

    def _start(name, cmd, env=None):
        base, n = name, 1
        while any(p.name == name for p in started):  # e.g. a restarted node: its own log
            n += 1
            name = f'{base}_{n}'
        log_dir = tmp_path / f'{name}_ros_log'
        log_dir.mkdir(exist_ok=True)
        proc_env = ros_harness.node_env(log_dir)
        proc_env.update(env or {})
        proc = ros_harness.RosProcess(name, cmd, tmp_path / f'{name}.log', proc_env, tmp_path)
        started.append(proc)
        return proc

    yield _start
    for proc in reversed(started):
        code = proc.stop()
        # Shown by pytest only when the test failed.
        sys.stdout.write(f'\n----- {proc.name} (exit {code}) log {proc.log_path} -----\n')
        sys.stdout.write(proc.log())


@pytest.fixture
def start_node(start_process, install_prefix):
    """
    Start an installed node executable, exactly what ``ros2 run compass_walker <name>`` runs.

    ``start_node(executable, node_name=None, params_file=None, parameters=None,
    remaps=None, extra_args=(), env=None)`` returns a :class:`RosProcess`.
    """
    def _start(executable, node_name=None, params_file=None, parameters=None,
               remaps=None, extra_args=(), env=None):
        exe = install_prefix / 'lib' / PACKAGE / executable
        assert exe.is_file() and os.access(exe, os.X_OK), f'{exe} is not an executable'
        cmd = [exe, *extra_args, *ros_harness.ros_args(node_name, params_file, parameters, remaps)]
        return start_process(node_name or executable, cmd, env=env)

    return _start


@pytest.fixture
def ros_node(request):
    """Yield a :class:`TestNode` named after the test."""
    name = 'test_' + re.sub(r'\W', '_', request.node.name)[:40]
    node = ros_harness.TestNode(name)
    yield node
    node.close()


@pytest.fixture
def param_client(ros_node):
    """Return a factory of ready :class:`ParamClient` objects, by remote node name."""
    def _make(remote_node_name, timeout=10.0):
        return ros_harness.ParamClient(ros_node, remote_node_name, timeout).wait()

    return _make
