//! Figure recipes (`recipes/*.toml`) and the sweep runner with its run cache.
