"""Swappable current controllers for the EDT simulator: pure laws behind one shared node wrapper.

- :mod:`edt_controller_ros.laws`: the laws (no ROS) and the registry ``LAWS``.
- :mod:`edt_controller_ros.state`: ``ControllerState``, the SI state a law sees.
- :mod:`edt_controller_ros.assembler`: how the stamped topics become one state.
- :mod:`edt_controller_ros.node`: the wrapper node and ``run_controller(law)``; its docstring shows
  how to write your own controller in about twenty lines.
- :mod:`edt_controller_ros.cli`: the console scripts.

Importing this package (or the laws) does not import rclpy.
"""
