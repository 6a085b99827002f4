"""Running nodes: executor, process runner, GC tuning, composed-mode outlets, pacing,
node processes and the component registry."""
