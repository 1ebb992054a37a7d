//! `granseg bench`: performance benchmarks.
//!
//! `granseg bench dsmc [--particles N,...] [--threads T,...] [--steps S] [--repeats R]`
//! runs the issue-3 DSMC benchmark (elastic Fourier flow, d = 3, `T+/T- = 2`,
//! `h = 30` mean free paths, 200 cells, `dt = 0.07` mean free times) and prints
//! collisions and moves per second (wall clock and per CPU-second), bytes per
//! particle and the speed-up on several threads; best of `R` repeats with the
//! spread, and the load average (the machine may be shared).

use clap::{Args as ClapArgs, Subcommand};

/// Arguments of `granseg bench`.
#[derive(ClapArgs)]
pub struct Args {
    /// Which benchmark.
    #[command(subcommand)]
    what: What,
}

/// The benchmarks.
#[derive(Subcommand)]
enum What {
    /// DSMC throughput: elastic Fourier flow, d = 3 (issue 3).
    Dsmc(DsmcArgs),
}

/// Options of `granseg bench dsmc`.
#[derive(ClapArgs)]
struct DsmcArgs {
    /// Gas particle counts (comma separated).
    #[arg(long, value_delimiter = ',', default_value = "200000,1000000")]
    particles: Vec<u64>,
    /// Thread counts (comma separated).
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Timed steps at 2e5 particles (scaled inversely with N, at least 20).
    #[arg(long, default_value_t = 300)]
    steps: u64,
    /// Repeats of each measurement (best and spread reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Print JSON lines instead of a table.
    #[arg(long)]
    json: bool,
}

/// Run `granseg bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Dsmc(a) => dsmc(a),
    }
}

fn dsmc(a: DsmcArgs) -> anyhow::Result<()> {
    use granseg_dsmc::bench;
    if a.repeats == 0 || a.threads.contains(&0) || a.particles.iter().any(|&n| n < 400) {
        return Err(crate::input_error(
            "granseg bench dsmc: --repeats and --threads must be >= 1 and --particles >= 400",
        ));
    }
    println!(
        "DSMC benchmark: elastic Fourier flow, d = 3, T+/T- = 2, h = 30 mfp, 200 cells, dt = 0.07 mft; load average {:.2} on {} cores",
        bench::load_average(),
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    );
    for &n in &a.particles {
        let steps = ((a.steps as f64 * 2e5 / n as f64).round() as u64).max(20);
        let mut best1 = None;
        for &t in &a.threads {
            let mut rs = Vec::new();
            let mut busy = Vec::new();
            for r in 0..a.repeats {
                let (x, e) = bench::run_detailed(n, t, 50, steps, 1 + r as u64)
                    .map_err(crate::input_error)?;
                rs.push(x);
                busy.push(e);
            }
            let ib = (0..rs.len()).fold(0, |b, i| {
                if rs[i].collisions_per_s > rs[b].collisions_per_s {
                    i
                } else {
                    b
                }
            });
            let best = rs[ib];
            let worst = rs
                .iter()
                .map(|r| r.collisions_per_s)
                .fold(f64::INFINITY, f64::min);
            let bcpu = rs
                .iter()
                .map(|r| r.collisions_per_cpu_s)
                .fold(0.0, f64::max);
            let wcpu = rs
                .iter()
                .map(|r| r.collisions_per_cpu_s)
                .fold(f64::INFINITY, f64::min);
            if t == 1 {
                best1 = Some(best.collisions_per_s);
            }
            let speedup = best1.map(|b| best.collisions_per_s / b).unwrap_or(f64::NAN);
            if a.json {
                println!("{}", serde_json::to_string(&best)?);
            } else {
                println!(
                    "N = {n:>8} threads = {t}: collisions/s {:.3e} (spread {:.3e}..{:.3e}), per core {:.3e}, per CPU-s {bcpu:.3e} (worst {wcpu:.3e}); moves/s {:.3e}, per CPU-s {:.3e}; acceptance {:.3}; {:.1} bytes/particle; threads busy {:.1}% of the time ({:.1}% in the parallel passes); speed-up vs 1 thread {speedup:.2}",
                    best.collisions_per_s,
                    worst,
                    best.collisions_per_s,
                    best.collisions_per_s_per_core,
                    best.moves_per_s,
                    best.moves_per_cpu_s,
                    best.acceptance,
                    best.bytes_per_particle,
                    100.0 * busy[ib].busy_s / (t as f64 * best.seconds),
                    100.0 * busy[ib].efficiency().unwrap_or(f64::NAN)
                );
            }
        }
    }
    println!("load average after: {:.2}", bench::load_average());
    Ok(())
}
