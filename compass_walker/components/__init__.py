"""ROS-free simulator, controller and analyzer logic exchanging plain dataclasses.

The ROS nodes (compass_walker.ros) and the standalone runner wire these same objects, so a run
over topics and a standalone run of one config give the same numbers.
"""
