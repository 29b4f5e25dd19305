"""ROS 2 adapters: message conversion, nodes, bag export and a launcher for the YAML launch files.
Thin layers over the library: parameters in, library calls, messages out."""
