//! Tracer diffusion coefficients and the thermal diffusion factor.
