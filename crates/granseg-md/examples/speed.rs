//! Quick throughput probe: `cargo run --release -p granseg-md --example speed -- N phi alpha`.
use granseg_md::{Setup, System};
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).map_or(10_000, |x| x.parse().unwrap());
    let phi: f64 = a.get(2).map_or(0.1, |x| x.parse().unwrap());
    let cell: Option<f64> = a.get(3).map(|x| x.parse().unwrap());
    let mut setup = Setup::periodic(3, n, phi, 1.0, 1);
    setup.numerics.cell_size = cell;
    let mut s = System::<3>::new(&setup).unwrap();
    s.run_events(20 * n as u64).unwrap();
    let c0 = *s.counters();
    let t0 = Instant::now();
    s.run_events(100 * n as u64).unwrap();
    let el = t0.elapsed().as_secs_f64();
    let c = *s.counters();
    println!(
        "N={n} phi={phi} cells={:?} events/s={:.3e} collisions/s={:.3e} stale frac={:.3} crossings/coll={:.3} bytes/particle={:.1}",
        s.cells(),
        (c.events() - c0.events()) as f64 / el,
        (c.collisions - c0.collisions) as f64 / el,
        (c.stale - c0.stale) as f64 / (c.events() - c0.events()) as f64,
        (c.crossings - c0.crossings) as f64 / (c.collisions - c0.collisions) as f64,
        s.bytes_per_particle()
    );
}
