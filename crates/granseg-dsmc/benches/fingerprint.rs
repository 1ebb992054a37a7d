//! `cargo bench -p granseg-dsmc --bench fingerprint -- --nocapture`: hashes of
//! the full state after a fixed number of steps (Case I, Case II, elastic,
//! d = 3 and 2, two impurity species; and the benchmark config), to check that
//! a change to the hot path leaves the trajectories bit-identical: build the
//! old and the new commit and compare the printed hashes.
use granseg_dsmc::config::{DriveKind, ImpuritySpecies};
use granseg_dsmc::{Dsmc, DsmcConfig};
use std::hash::{Hash, Hasher};

fn config(kind: DriveKind, d: u32) -> DsmcConfig {
    let mut c = DsmcConfig::new(d, 6000, 8.0);
    c.system.alpha = if kind == DriveKind::None { 1.0 } else { 0.9 };
    c.system.temperature_ratio = 2.0;
    c.drive.kind = kind;
    c.numerics.cells = Some(24);
    c.numerics.cell_blocks = Some(6);
    c.numerics.monitor_interval = Some(1.0);
    c.sampling.block_time = 2.0;
    c.impurities.push(ImpuritySpecies {
        name: None,
        mu: 2.0,
        omega: 1.0,
        alpha0: 0.9,
        particles: 3000,
    });
    c.impurities.push(ImpuritySpecies {
        name: None,
        mu: 0.5,
        omega: 0.7,
        alpha0: 0.8,
        particles: 1000,
    });
    c
}

#[test]
fn fingerprint() {
    for d in [3u32, 2] {
        for kind in [DriveKind::CaseI, DriveKind::CaseIi, DriveKind::None] {
            let cfg = config(kind, d);
            let mut sim = Dsmc::new(&cfg, 42).unwrap();
            sim.advance(100);
            sim.start_sampling();
            sim.advance(150);
            let b = sim.take_block();
            let st = sim.state();
            let mut h = std::collections::hash_map::DefaultHasher::new();
            serde_json::to_string(&st).unwrap().hash(&mut h);
            serde_json::to_string(&b).unwrap().hash(&mut h);
            println!(
                "d={d} {kind:?}: {:016x} collisions {} imp {}",
                h.finish(),
                st.totals.collisions,
                st.totals.impurity_collisions
            );
        }
    }
    // the benchmark config
    let cfg = granseg_dsmc::bench::fourier_config(20000);
    let mut sim = Dsmc::new(&cfg, 3).unwrap();
    sim.advance(200);
    let mut h = std::collections::hash_map::DefaultHasher::new();
    serde_json::to_string(&sim.state()).unwrap().hash(&mut h);
    println!("bench: {:016x}", h.finish());
}
