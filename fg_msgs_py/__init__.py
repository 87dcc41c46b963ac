"""Wire types for fg_nodes: ROS 2 Jazzy common_interfaces messages and typed domain views."""
