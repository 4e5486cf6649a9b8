"""
Point the ROS wheels' exported CMake files at this interpreter's include directories.

The ``ros-<distro>-*`` wheels were built in a manylinux container: their
``share/**/*.cmake`` name ``/opt/python/cp311-cp311/include/python3.11`` and that
interpreter's numpy include directory, which do not exist here, so configuring
any interface package fails until they are rewritten.

    python tools/ros/cmake_paths.py <venv>/share
"""

import pathlib
import re
import sys
import sysconfig

import numpy

BUILDER = '/opt/python/'


def replacements():
    """Return ``[(pattern, replacement)]``, numpy's first (its path holds the Python prefix)."""
    return [
        (re.compile(r'/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/(?:_core|core)/include'),
         numpy.get_include()),
        (re.compile(r'/opt/python/cp3\d+-cp3\d+/include/python3\.\d+'), sysconfig.get_paths()['include']),
    ]


def rewrite(share: pathlib.Path) -> int:
    """Rewrite the builder's include paths in ``share/**/*.cmake``; return how many files changed."""
    changed = 0
    rules = replacements()
    for path in share.rglob('*.cmake'):
        text = path.read_text(errors='surrogateescape')
        if BUILDER not in text:
            continue
        new = text
        for pattern, replacement in rules:
            new = pattern.sub(lambda _m, r=replacement: r, new)
        if new != text:
            path.write_text(new, errors='surrogateescape')
            changed += 1
    return changed


if __name__ == '__main__':
    count = rewrite(pathlib.Path(sys.argv[1]))
    print(f'  {count} file(s) rewritten (python include {sysconfig.get_paths()["include"]}, '
          f'numpy include {numpy.get_include()})')
