#![allow(clippy::needless_range_loop)]
//! Elastic Couette energy-balance check: dq/dy = -P_xy dU_x/dy.
use granseg_analysis::profile::field;
use granseg_dsmc::{Dsmc, DsmcConfig};

fn main() {
    let mut c = DsmcConfig::new(3, 40000, 15.0);
    c.walls.lower.velocity = Some(-2.0);
    c.walls.upper.velocity = Some(2.0);
    c.numerics.cells = Some(45);
    c.sampling.block_time = 200.0;
    c.sampling.sample_every = 1;
    let mut sim = Dsmc::new(&c, 3).unwrap();
    sim.equilibrate();
    let mut acc = vec![[0.0f64; 4]; 45];
    let nb = 5;
    for _ in 0..nb {
        let b = sim.sample_block();
        for cc in 0..45 {
            acc[cc][0] += b.fields[field::QY][cc] / nb as f64;
            acc[cc][1] += b.fields[field::PXY][cc] / nb as f64;
            acc[cc][2] += b.fields[field::UX][cc] / nb as f64;
            acc[cc][3] += b.fields[field::T][cc] / nb as f64;
        }
    }
    let y = sim.empty_series().y;
    for cc in (0..45).step_by(3) {
        println!(
            "y {:7.3} q {:.5} pxy {:.5} ux {:.4} T {:.4}",
            y[cc], acc[cc][0], acc[cc][1], acc[cc][2], acc[cc][3]
        );
    }
    let (a, b) = (9, 35);
    let dq = acc[b][0] - acc[a][0];
    let pxy: f64 = (a..=b).map(|c| acc[c][1]).sum::<f64>() / (b - a + 1) as f64;
    let du = acc[b][2] - acc[a][2];
    println!("dq = {dq:.5}, -Pxy dU = {:.5}", -pxy * du);
}
