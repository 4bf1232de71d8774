"""The engineer's report: from a measured LAT100 curve to a fitted scenario, a road prediction and a self-contained HTML page."""
