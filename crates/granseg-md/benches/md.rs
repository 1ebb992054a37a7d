//! Throughput of the MD engine (divan): events and collisions per second
//! for elastic hard spheres in a periodic box (d = 3, phi = 0.1, N = 1e4 and
//! 1e5) and for the inelastic white-noise heated case.
//! `cargo bench -p granseg-md`; `granseg md bench` prints events/s directly.

use divan::Bencher;
use granseg_md::setup::{Drive, DriveKind, Xi2Rule};
use granseg_md::{Setup, System};

fn main() {
    divan::main();
}

fn prepared(n: usize, alpha: f64) -> System<3> {
    let mut setup = Setup::periodic(3, n, 0.1, alpha, 1);
    if alpha < 1.0 {
        setup.drive = Drive {
            kind: DriveKind::WhiteNoise,
            rule: Xi2Rule::LocalBalance,
            ..Drive::default()
        };
    }
    let mut s = System::<3>::new(&setup).unwrap();
    s.run_events(10 * n as u64).unwrap();
    s
}

#[divan::bench(args = [10_000, 100_000], sample_count = 5, sample_size = 1)]
fn elastic_1e6_events(b: Bencher, n: usize) {
    let mut s = prepared(n, 1.0);
    b.counter(divan::counter::ItemsCount::new(1_000_000usize))
        .bench_local(|| s.run_events(1_000_000).unwrap());
}

#[divan::bench(args = [10_000], sample_count = 5, sample_size = 1)]
fn heated_alpha09_1e6_events(b: Bencher, n: usize) {
    let mut s = prepared(n, 0.9);
    b.counter(divan::counter::ItemsCount::new(1_000_000usize))
        .bench_local(|| s.run_events(1_000_000).unwrap());
}
