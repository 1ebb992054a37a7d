#![allow(clippy::needless_range_loop)]
//! Bit-identical results with 1 and 2 threads, and after checkpoint/resume.

use granseg_dsmc::config::{DriveKind, ImpuritySpecies};
use granseg_dsmc::{Dsmc, DsmcConfig, DsmcState};

fn config() -> DsmcConfig {
    let mut c = DsmcConfig::new(3, 6000, 8.0);
    c.system.alpha = 0.9;
    c.system.temperature_ratio = 2.0;
    c.drive.kind = DriveKind::CaseI;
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

fn run_in_pool(
    threads: usize,
    cfg: &DsmcConfig,
    steps: u64,
) -> (DsmcState, Vec<granseg_analysis::profile::BlockProfile>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Dsmc::new(cfg, 42).unwrap();
        sim.advance(steps / 2);
        sim.start_sampling();
        let mut blocks = Vec::new();
        sim.advance(steps / 4);
        blocks.push(sim.take_block());
        sim.advance(steps / 4);
        blocks.push(sim.take_block());
        (sim.state(), blocks)
    })
}

#[test]
fn one_and_two_threads_bit_identical() {
    for kind in [DriveKind::CaseI, DriveKind::CaseIi, DriveKind::None] {
        let mut cfg = config();
        cfg.drive.kind = kind;
        let (s1, b1) = run_in_pool(1, &cfg, 400);
        let (s2, b2) = run_in_pool(2, &cfg, 400);
        assert_eq!(s1, s2, "{kind:?}");
        assert_eq!(b1, b2, "{kind:?}");
        assert!(s1.totals.collisions > 0 && s1.totals.impurity_collisions > 0);
    }
}

#[test]
fn resume_from_checkpoint_is_bit_identical() {
    for kind in [DriveKind::CaseI, DriveKind::CaseIi] {
        let mut cfg = config();
        cfg.drive.kind = kind;
        let mut a = Dsmc::new(&cfg, 9).unwrap();
        a.advance(150);
        a.start_sampling();
        a.advance(77);
        // checkpoint mid-block, through JSON text
        let text = serde_json::to_string(&a.state()).unwrap();
        a.advance(123);
        let ba = a.take_block();
        let st: DsmcState = serde_json::from_str(&text).unwrap();
        let mut b = Dsmc::from_state(st).unwrap();
        b.advance(123);
        let bb = b.take_block();
        assert_eq!(a.state(), b.state(), "{kind:?}");
        assert_eq!(ba, bb, "{kind:?}");
    }
}
