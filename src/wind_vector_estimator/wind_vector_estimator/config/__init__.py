"""Parameters: the one schema, params-file loading, and core configs built from values."""
