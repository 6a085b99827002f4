"""Motor logs in and estimates out (CSV), shared by wind_replay, wind_player and the report."""
