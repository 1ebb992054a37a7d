//! The impurity (tracer): cooling rate and temperature ratios.
