"""The ROS 2 shell: thin nodes that turn messages into core calls and core results into messages."""
