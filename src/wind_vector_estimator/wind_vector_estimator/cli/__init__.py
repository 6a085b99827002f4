"""Command-line tools: wind_stack, wind_replay, the report, the UIUC converter, ping."""
