# Build and test compass_walker + compass_walker_msgs on real ROS 2 binary
# distributions: Humble on Ubuntu 22.04, Jazzy and Kilted on Ubuntu 24.04.
#
# NOTE: this workflow has NOT been run.  The machines this project is developed
# and CI-tested on have no GitHub Actions runner, no Ubuntu and no ROS
# distribution (only the unofficial ros-jazzy-* and ros-kilted-* wheels from
# PyPI, see tools/ros_dev_env.sh and docs/ros.md, which .ci/run tests on).
# Treat the first run on GitHub as the first real test of this file.
#
# The interface package is nested in the repository (msg_defs/), where colcon's
# default crawl does not look (it stops at the outer package), hence the
# explicit base paths in colcon-defaults.  action-ros-ci checks the repository
# out as ros_ws/src/<repository name> and runs colcon from ros_ws/.
name: ros

on:
  push:
    branches: [main]
  pull_request:
  workflow_dispatch:

jobs:
  ros2:
    name: ROS 2 ${{ matrix.ros_distro }} (${{ matrix.os }})
    runs-on: ${{ matrix.os }}
    timeout-minutes: 60
    strategy:
      fail-fast: false
      matrix:
        include:
          - ros_distro: humble
            os: ubuntu-22.04
          - ros_distro: jazzy
            os: ubuntu-24.04
          - ros_distro: kilted
            os: ubuntu-24.04
    steps:
      - uses: ros-tooling/setup-ros@v0.7
        with:
          required-ros-distributions: ${{ matrix.ros_distro }}
      # The recorder node and the bag tests need rosbags (pure Python, PyPI only:
      # no rosdep key is known for it, so it is not in package.xml).
      - name: pip install rosbags
        run: |
          sudo python3 -m pip install rosbags \
            || sudo python3 -m pip install --break-system-packages rosbags
      - uses: ros-tooling/action-ros-ci@v0.4
        with:
          target-ros2-distro: ${{ matrix.ros_distro }}
          package-name: compass_walker compass_walker_msgs
          vcs-repo-file-url: ''
          colcon-defaults: |
            {
              "list": {
                "base-paths": [
                  "src/${{ github.event.repository.name }}",
                  "src/${{ github.event.repository.name }}/msg_defs"
                ]
              },
              "build": {
                "base-paths": [
                  "src/${{ github.event.repository.name }}",
                  "src/${{ github.event.repository.name }}/msg_defs"
                ]
              },
              "test": {
                "base-paths": [
                  "src/${{ github.event.repository.name }}",
                  "src/${{ github.event.repository.name }}/msg_defs"
                ]
              }
            }
        env:
          # The harness in test/ros requires the real ROS environment here:
          # fail instead of skipping when rclpy or the install space is missing.
          COMPASS_REQUIRE_ROS: '1'
      - name: Upload colcon logs
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: colcon-logs-${{ matrix.ros_distro }}
          path: ros_ws/log

  # The ROS-free install: `pip install .` must put compass-walker on PATH and
  # ship the .msg definitions, with no ROS anywhere (Python 3.10 = Humble's).
  pip:
    name: plain pip install (Python ${{ matrix.python }})
    runs-on: ubuntu-22.04
    strategy:
      matrix:
        python: ['3.10', '3.12']
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: ${{ matrix.python }}
      - name: pip install . and check the console script and package data
        run: |
          python -m venv /tmp/venv
          /tmp/venv/bin/pip install .
          test -x /tmp/venv/bin/compass-walker
          test ! -e /tmp/venv/bin/simulator
          cd /tmp && /tmp/venv/bin/python -c "
          from compass_walker.interfaces import message_definitions, parameter_presets
          defs = message_definitions()
          assert 'compass_walker_msgs/msg/WalkerState' in defs, sorted(defs)
          assert 'uvpdw' in parameter_presets()
          print(sorted(defs))"
