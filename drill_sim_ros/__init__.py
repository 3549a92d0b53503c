"""drill_sim_ros: a virtual drilling rig (ROS 2 Jazzy node, headless runs, bags).

Importing the package fixes the instruction-set baseline the solver's kernels and the linear
algebra run on, before numba compiles anything and, where it has not loaded yet, before numpy
loads (:mod:`drill_sim_ros.core.instruction_set`): a case gives the same numbers on every
machine of its class.
"""

from drill_sim_ros.core.instruction_set import apply_baseline as _apply_baseline

_apply_baseline()
