//! Figures (SVG and PNG) of theory curves and simulation points with error bars.
