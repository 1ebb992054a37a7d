#![allow(clippy::needless_range_loop)]
//! `cargo bench -p granseg-dsmc`: the issue-3 DSMC benchmark (elastic Fourier
//! flow, d = 3, T+/T- = 2, h = 30 mfp, 200 cells, dt = 0.07 mft), 1 and 2
//! threads at 2e5 and 1e6 particles, best of `GRANSEG_BENCH_REPEATS` (default 3).

fn main() {
    let repeats: usize = std::env::var("GRANSEG_BENCH_REPEATS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average before: {}", load.trim());
    for &n in &[200_000u64, 1_000_000] {
        let steps = if n > 500_000 { 60 } else { 300 };
        for threads in [1usize, 2] {
            let mut rs = Vec::new();
            for r in 0..repeats {
                match granseg_dsmc::bench::run(n, threads, 100, steps, 1 + r as u64) {
                    Ok(x) => rs.push(x),
                    Err(e) => {
                        eprintln!("{e}");
                        return;
                    }
                }
            }
            let best = rs.iter().map(|r| r.collisions_per_s).fold(0.0, f64::max);
            let worst = rs
                .iter()
                .map(|r| r.collisions_per_s)
                .fold(f64::INFINITY, f64::min);
            let bm = rs.iter().map(|r| r.moves_per_s).fold(0.0, f64::max);
            let bc = rs
                .iter()
                .map(|r| r.collisions_per_cpu_s)
                .fold(0.0, f64::max);
            let wc = rs
                .iter()
                .map(|r| r.collisions_per_cpu_s)
                .fold(f64::INFINITY, f64::min);
            let bmc = rs.iter().map(|r| r.moves_per_cpu_s).fold(0.0, f64::max);
            println!(
                "N = {n:>8}  threads = {threads}  collisions per CPU-s best {bc:.3e} (worst {wc:.3e})  moves per CPU-s best {bmc:.3e}"
            );
            println!(
                "N = {n:>8}  threads = {threads}  collisions/s best {best:.3e} (worst {worst:.3e})  per core {:.3e}  moves/s best {bm:.3e}  acceptance {:.3}  bytes/particle {:.1}",
                best / threads as f64,
                rs[0].acceptance,
                rs[0].bytes_per_particle
            );
        }
    }
    // Enskog case (issue 4): the same problem in the dense gas units (h = 30 and dt = 0.07
    // Enskog mean free paths and times, `enskog::bench_config`), one thread
    for phi in [1e-4, 0.1, 0.2] {
        if let Ok(e) = granseg_dsmc::enskog::bench_run(200_000, phi, 50, 200, 1) {
            println!(
                "Enskog phi = {phi}: N = 200000  threads = 1  collisions per CPU-s {:.3e}  moves per CPU-s {:.3e}  acceptance {:.3}",
                e.collisions_per_cpu_s, e.moves_per_cpu_s, e.acceptance
            );
        }
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average after: {}", load.trim());
}
