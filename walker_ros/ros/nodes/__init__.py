"""The node shells: one module a node, each a ``WalkerNode`` that wires its core module to its
topics, and a ``main`` (the executable of ``ros2 run walker_ros <name>``)."""
