//! Slab runs (Case I: white-noise with local balance between thermal walls;
//! Case II: sheared thermal walls with given speeds) and a bulk estimate of
//! `lambda* = -q_y / (lambda0(T) dT/dy)`, `lambda0 = (15/4) eta0`,
//! `eta0 = 5 sqrt(T)/(16 sqrt(pi))` (d = 3, dilute).
//!
//! `cargo run --release -p granseg-md --example slab -- CASE ALPHA N H_MFP U T_UP TRANS BLOCKS BLOCK_TIME`
use granseg_md::setup::{Drive, DriveKind, Wall, WallKind, Walls, Xi2Rule};
use granseg_md::{Setup, System};
use std::f64::consts::PI;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let arg = |k: usize, d: &str| a.get(k).cloned().unwrap_or(d.to_string());
    let case: u32 = arg(1, "2").parse().unwrap();
    let alpha: f64 = arg(2, "0.9").parse().unwrap();
    let n: usize = arg(3, "20000").parse().unwrap();
    let h_mfp: f64 = arg(4, "20").parse().unwrap();
    let u: f64 = arg(5, "1.0").parse().unwrap();
    let t_up: f64 = arg(6, "1.0").parse().unwrap();
    let trans: f64 = arg(7, "400").parse().unwrap();
    let blocks: usize = arg(8, "10").parse().unwrap();
    let block_time: f64 = arg(9, "100").parse().unwrap();
    let phi = 0.005;
    let nd = phi / (PI / 6.0);
    let mfp = 1.0 / (2f64.sqrt() * PI * nd);
    let mut setup = Setup::periodic(3, n, phi, alpha, 17);
    setup.system.h = Some(h_mfp * mfp);
    setup.sampling.slabs = 20;
    let (ul, uu) = if case == 2 {
        (-0.5 * u, 0.5 * u)
    } else {
        (0.0, 0.0)
    };
    setup.walls = Some(Walls {
        lower: Wall {
            kind: WallKind::Thermal,
            temperature: 1.0,
            velocity: ul,
        },
        upper: Wall {
            kind: WallKind::Thermal,
            temperature: t_up,
            velocity: uu,
        },
    });
    if case == 1 {
        setup.drive = Drive {
            kind: DriveKind::WhiteNoise,
            rule: Xi2Rule::LocalBalance,
            ..Drive::default()
        };
    }
    let mut s = System::<3>::new(&setup).unwrap();
    let tau = s.mean_free_time();
    println!(
        "h = {:.1}, box {:?}, cells {:?}, tau = {tau:.3}",
        h_mfp * mfp,
        s.box_lengths(),
        s.cells()
    );
    let t0 = std::time::Instant::now();
    // Case II feedback on the wall speed during the transient: in the bulk,
    // viscous heating -Pxy dux/dy must balance the gas-gas dissipation, and the
    // heating scales as U^2, so U <- U (dissipation/heating)^{1/2} (damped).
    let nfb = if case == 2 && alpha < 1.0 { 8 } else { 0 };
    let mut uw = u;
    let chunk = trans / (nfb + 1) as f64;
    s.run_until(chunk * tau).unwrap();
    for k in 0..nfb {
        s.start_sampling();
        s.run_until((k + 2) as f64 * chunk * tau).unwrap();
        s.end_block();
        let b = &s.series().unwrap().blocks[0];
        let ns = b.fields["T"].len();
        let dy = s.box_lengths()[1] / ns as f64;
        let (mut heat, mut diss) = (0.0, 0.0);
        for j in ns / 4..ns - ns / 4 {
            let du = (b.fields["ux"][j + 1] - b.fields["ux"][j - 1]) / (2.0 * dy);
            heat += -b.fields["Pxy"][j] * du;
            diss += b.fields["dissipation"][j];
        }
        let r = diss / heat;
        uw *= r.clamp(0.25, 4.0).powf(0.35);
        s.set_wall_velocities(-0.5 * uw, 0.5 * uw).unwrap();
        println!("feedback {k}: dissipation/heating = {r:.4}, U = {uw:.4}");
    }
    s.start_sampling();
    for b in 0..blocks {
        s.run_until((trans + (b + 1) as f64 * block_time) * tau)
            .unwrap();
        s.end_block();
    }
    let el = t0.elapsed().as_secs_f64();
    let c = s.counters();
    println!(
        "events/s {:.3e}, collisions {} TC fraction {:.2e} walls {}",
        c.events() as f64 / el,
        c.collisions,
        s.tc_fraction(),
        c.wall
    );
    let series = s.series().unwrap();
    let ns = series.y.len();
    let mean = |name: &str| -> Vec<f64> {
        (0..ns)
            .map(|k| {
                series.blocks.iter().map(|b| b.fields[name][k]).sum::<f64>()
                    / series.blocks.len() as f64
            })
            .collect()
    };
    let (nn, t, ux, pxy, pyy, qy) = (
        mean("n"),
        mean("T"),
        mean("ux"),
        mean("Pxy"),
        mean("Pyy"),
        mean("qy"),
    );
    println!(
        "{:>8} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9}",
        "y", "n", "T", "ux", "Pxy", "Pyy", "qy"
    );
    for k in 0..ns {
        println!(
            "{:8.2} {:9.5} {:8.4} {:8.4} {:9.5} {:9.5} {:9.5}",
            series.y[k], nn[k], t[k], ux[k], pxy[k], pyy[k], qy[k]
        );
    }
    // lambda* per block in the bulk (central slabs), centred differences
    let dy = series.y[1] - series.y[0];
    let mut lam = Vec::new();
    for b in &series.blocks {
        let (t, q) = (&b.fields["T"], &b.fields["qy"]);
        let mut acc = 0.0;
        let mut cnt = 0.0;
        for k in ns / 4..ns - ns / 4 {
            let dt = (t[k + 1] - t[k - 1]) / (2.0 * dy);
            let lam0 = 15.0 / 4.0 * 5.0 / (16.0 * PI.sqrt()) * t[k].sqrt();
            acc += -q[k] / (lam0 * dt);
            cnt += 1.0;
        }
        lam.push(acc / cnt);
    }
    let m = lam.iter().sum::<f64>() / lam.len() as f64;
    let e = (lam.iter().map(|x| (x - m).powi(2)).sum::<f64>()
        / (lam.len() as f64 - 1.0)
        / lam.len() as f64)
        .sqrt();
    println!("bulk lambda* = {m:.4} +- {e:.4} (central half, centred differences)");
}
