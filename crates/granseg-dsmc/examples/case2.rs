#![allow(clippy::needless_range_loop)]
//! Case II feedback demo: `cargo run --release --example case2 -- N h alpha`.
use granseg_analysis::profile::field;
use granseg_dsmc::config::DriveKind;
use granseg_dsmc::{Dsmc, DsmcConfig};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: u64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(20000);
    let h: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(15.0);
    let alpha: f64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.9);
    let mut c = DsmcConfig::new(3, n, h);
    c.system.alpha = alpha;
    c.system.temperature_ratio = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(1.0);
    c.drive.kind = DriveKind::CaseIi;
    c.numerics.monitor_interval = Some(10.0);
    c.sampling.block_time = 100.0;
    let mut sim = Dsmc::new(&c, 3).unwrap();
    println!("U0 = {:?}", sim.wall_speeds());
    let st = sim.equilibrate();
    for r in sim.monitor_history() {
        println!(
            "t = {:8.2} E = {:.4} U = {:.4} R = {:.4}",
            r.time, r.energy, r.wall_speed, r.heating_ratio
        );
    }
    println!("{st:?}");
    let b = sim.sample_block();
    let f = &b.fields;
    let s = sim.empty_series();
    for (c, y) in s.y.iter().enumerate().step_by(3) {
        println!(
            "y {y:7.3} n {:.4} T {:.4} ux {:.4} qy {:.5} pxy {:.5} pyy {:.5} diss {:.5}",
            f[field::N][c],
            f[field::T][c],
            f[field::UX][c],
            f[field::QY][c],
            f[field::PXY][c],
            f[field::PYY][c],
            f[field::DISSIPATION][c]
        );
    }
    println!("U = {:?}, totals {:?}", sim.wall_speeds(), sim.totals());
}
