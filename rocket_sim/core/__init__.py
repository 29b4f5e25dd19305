"""Physics core: numpy, scipy and numba only, no ROS and no file formats."""
