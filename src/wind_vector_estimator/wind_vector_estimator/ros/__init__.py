"""ROS 2 plumbing: message conversions, parameter declaration, diagnostics, runtime, nodes."""
