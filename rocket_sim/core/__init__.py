"""Physics core: numpy/scipy only, no ROS and no file formats."""
