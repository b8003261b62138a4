"""The closed loop without ROS: SI samples at the seam, the lockstep protocol, the settings.

- :mod:`~edt_sim_ros.loop.sample`: :class:`~edt_sim_ros.loop.sample.Sample`, the state once
  per control period in SI units (what the tracker, the laws and the message encoders read);
- :mod:`~edt_sim_ros.loop.protocol`: :class:`~edt_sim_ros.loop.protocol.ClosedLoop`, send a
  sample, receive commands (switch fractions u in [0, 1]), step; its transport and recorder;
- :mod:`~edt_sim_ros.loop.settings`: :class:`~edt_sim_ros.loop.settings.LoopSettings`, each knob
  declared once (the sim node's parameters and the CLI flags derive from it);
- :mod:`~edt_sim_ros.loop.status`: the status reports and the summary's wall-time parts;
- :mod:`~edt_sim_ros.loop.in_process`: the law in this process, and the plug-in loader's
  :func:`~edt_sim_ros.loop.in_process.law_from_spec`.

Nothing here imports rclpy or a message module (a test proves it); messages, the graph and bags
are :mod:`edt_sim_ros.nodes`'s.
"""
