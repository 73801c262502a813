"""GID in task space: the servo-constraint (10) on a frame's deviation norm measure phi = e_x^T W e_x, with
secondary objectives in the null-control (the paper's future work, issue "Task space").

- :mod:`.law`: the task-space objects, one function each, named after the joint-space ones they
  generalise (phi (6), phi_dot (8), A (12), B (13), the feedforward guard's B' and w).
- :mod:`.objectives`: the secondary objectives, one file each, behind one protocol.
- :mod:`.controller`: :class:`TaskSpaceGIDController`, with the ``reset``/``step`` of every controller.
"""
