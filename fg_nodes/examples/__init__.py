"""Small example nodes: a talker and a listener, and a toy lock-step plant and controller.

They use only the runtime seam, so the same files run under rclpy, dds and inproc.
"""
