"""fg_nodes: the VME multi-board controller of a force-guided assembly thesis as a ROS 2 node graph.

Subpackages:
    core      pure numerics (kinematics, fixels, accommodation design, control laws,
              observer, JR3 decoupling, stability, plant physics); no middleware.
    runtime   the rclpy-compatible seam and its backends (rclpy, dds, inproc).
    boards    one node per VME board, plus the plant and the recorder.
    analysis  bag -> metrics, tables, figures.
    cli       the ``fg`` command.
"""

__version__ = "0.1.0"
