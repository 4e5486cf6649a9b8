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
The ``main()`` of the node executables: init, build the nodes, spin, clean exit.

Exit codes: 0 after SIGINT/SIGTERM (rclpy's signal handlers shut the context
down; the executor returns), 2 when the parameters are invalid (the reason is
logged; nothing is published).
"""

import sys
import threading

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.logging import get_logger

#: What a node constructor raises for bad parameters (WalkerConfig: ValueError).
PARAMETER_ERRORS = (ValueError, InvalidParameterTypeException, InvalidParameterValueException)


class RejectedConfiguration(Exception):
    """The parameters of a node are invalid; the message says which and why."""


def build(factory, name):
    """Return ``factory()``, turning a parameter error into RejectedConfiguration."""
    try:
        return factory()
    except RejectedConfiguration:
        raise
    except PARAMETER_ERRORS as exc:
        raise RejectedConfiguration(f'{name}: invalid parameters: {exc}') from exc


def spin_once(executor, timeout):
    """
    Spin once; a message rclpy cannot convert is logged and dropped, not fatal.

    rclpy raises a RuntimeError from inside the executor ("Unable to convert
    call argument ... to Python object", ros2/rclpy#848) when the conversion
    of a received message to Python fails; seen once here under heavy load.
    Any other exception propagates.
    """
    try:
        executor.spin_once(timeout_sec=timeout)
    except RuntimeError as exc:
        if 'convert' not in str(exc):
            raise
        get_logger('compass_walker').error(f'dropped a message rclpy could not convert: {exc}')


def spin_until_stopped(executor, stop):
    """Spin ``executor`` until rclpy shuts down or ``stop`` is set."""
    try:
        while rclpy.ok() and not stop.is_set():
            spin_once(executor, 0.5)
    except ExternalShutdownException:
        pass


def run(factories, args=None):
    """
    Init rclpy, build ``factories`` ``[(name, callable)]``, spin them until shut down.

    Each node has its own SingleThreadedExecutor on its own thread (the first
    on the main thread, where the signals arrive), so the three nodes of
    ``walker`` run as three processes would, without sharing a wait set.
    rclpy's MultiThreadedExecutor is not used: with rclpy 7.1.6 it stalled
    them (its wait loop at 100 % CPU, a few ticks per second) whenever another
    process subscribed to their topics (cf. ros2/rclpy#1223).  An exception in
    a node's thread stops all of them and propagates.
    """
    rclpy.init(args=args if args is not None else sys.argv)
    nodes = []
    try:
        for name, factory in factories:
            nodes.append(build(factory, name))
        executors = [SingleThreadedExecutor() for _ in nodes]
        for executor, node in zip(executors, nodes):
            executor.add_node(node)
        stop, errors = threading.Event(), []

        def worker(executor):
            try:
                spin_until_stopped(executor, stop)
            except Exception as exc:  # noqa: BLE001  (the main thread re-raises it)
                errors.append(exc)
                stop.set()

        threads = [threading.Thread(target=worker, args=(executor,),
                                    name=f'{node.get_name()} executor')
                   for executor, node in zip(executors[1:], nodes[1:])]
        for thread in threads:
            thread.start()
        if threads:
            get_logger('compass_walker').info(
                f'spinning {", ".join(n.get_name() for n in nodes)} on {len(nodes)} threads, '
                'one executor each')
        try:
            spin_until_stopped(executors[0], stop)
        finally:
            stop.set()
            for thread in threads:
                thread.join()
            for executor in executors:
                executor.shutdown()
        if errors:
            raise errors[0]
    except RejectedConfiguration as exc:
        get_logger('compass_walker').error(str(exc))
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
