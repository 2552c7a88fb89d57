"""Viz service: the live stack drawn into Rerun (a viewer or an .rrd file)."""
