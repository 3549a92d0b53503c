"""The physics core of drill_sim_ros: numpy/scipy/numba only, no ROS import.

Importing it has no side effects; :mod:`.kernel_cache` keeps numba's on-disk cache
consistent when a simulation is built.
"""
