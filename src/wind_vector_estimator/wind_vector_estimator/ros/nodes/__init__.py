"""The stack's nodes: observer, fusion, log player, recorder."""
