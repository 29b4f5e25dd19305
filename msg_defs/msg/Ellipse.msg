# A landing ellipse: semi-axes in m, azimuth of the major axis in degrees clockwise from north.
float64 semi_major
float64 semi_minor
float64 azimuth_deg
# Probability a 2-D Gaussian holds inside it (0.393 for 1 sigma, 0.865 for 2 sigma) and the fraction of
# simulated landings inside it.
float64 gaussian_content
float64 empirical_content
