"""ROS 2 adapters: message conversion, nodes, bag export and a launcher for the YAML launch files.
Thin layers over the library: parameters in, library calls, messages out."""

from rocket_sim import kernel_cache

kernel_cache.configure()  # the nodes configure the process, before their modules import a kernel
