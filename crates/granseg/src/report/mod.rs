//! Reports (`report.md`, self-contained `report.html`) comparing theory and simulation.
